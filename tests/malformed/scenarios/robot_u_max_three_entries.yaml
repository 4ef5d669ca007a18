# malformed: a 3-vector for an input bound
name: robot_u_max_three_entries
duration: 0.1
robot:
  u_max: [1.0, 1.0, 1.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
