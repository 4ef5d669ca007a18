# malformed: u_min > u_max
name: robot_u_min_above_u_max
duration: 0.1
robot:
  u_min: [2.0, -1.0]
  u_max: [1.0, 1.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
