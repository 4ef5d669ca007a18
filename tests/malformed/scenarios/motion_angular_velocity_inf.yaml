# malformed: an infinite angular velocity
name: motion_angular_velocity_inf
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      angular_velocity: [0.0, 0.0, .inf]
