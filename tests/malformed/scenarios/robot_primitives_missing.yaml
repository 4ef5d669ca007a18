# malformed: a robot without primitives
name: robot_primitives_missing
duration: 0.1
robot:
  start: [0.0, 0.0, 0.0]
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
