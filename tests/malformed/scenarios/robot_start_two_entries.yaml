# malformed: a 2-vector for a 3-vector
name: robot_start_two_entries
duration: 0.1
robot:
  start: [0.0, 0.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
