# malformed: waypoints without times
name: motion_waypoints_times_missing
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
      points: [[0, 0, 0], [1, 0, 0]]
