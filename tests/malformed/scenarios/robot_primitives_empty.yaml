# malformed: an empty primitive list
name: robot_primitives_empty
duration: 0.1
robot:
  primitives: []
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
