# malformed: an inward infinite bound
name: robot_u_min_plus_inf
duration: 0.1
robot:
  u_min: [.inf, -1.0]
  u_max: [.inf, 1.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
