# malformed: a single waypoint
name: motion_waypoints_one_point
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
      times: [0.0]
      points: [[0, 0, 0]]
