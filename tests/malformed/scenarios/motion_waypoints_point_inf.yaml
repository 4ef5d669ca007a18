# malformed: an infinite entry in a waypoint
name: motion_waypoints_point_inf
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      type: waypoints
      times: [0.0, 1.0]
      points: [[5.0, 0.0, 0.0], [.inf, 0.0, 0.0]]
