# malformed: a string in the times list
name: motion_waypoints_time_string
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
      times: [0.0, soon]
      points: [[0, 0, 0], [1, 0, 0]]
