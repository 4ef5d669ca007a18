# malformed: a 2-vector velocity
name: motion_velocity_two_entries
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      velocity: [-1.0, 0.0]
