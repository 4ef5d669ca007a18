# malformed: fewer points than times
name: motion_waypoints_points_count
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
      points: [[0, 0, 0]]
