# malformed: a string inside a vector
name: robot_start_string_entry
duration: 0.1
robot:
  start: [0.0, x, 0.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
