# malformed: a NaN waypoint time
name: motion_waypoints_time_nan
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
      times: [0.0, .nan, 2.0]
      points: [[5.0, 0.0, 0.0], [4.0, 0.0, 0.0], [3.0, 0.0, 0.0]]
