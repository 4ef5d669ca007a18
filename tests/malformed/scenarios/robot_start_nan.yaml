# malformed: a NaN entry in the start position
name: robot_start_nan
duration: 0.1
robot:
  start: [0.0, .nan, 0.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
