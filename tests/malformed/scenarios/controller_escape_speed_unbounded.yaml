# malformed: escape: horizon with an unbounded U and no escape_speed: the ray candidates would have no end
name: controller_escape_speed_unbounded
duration: 0.1
robot:
  u_min: [-.inf, -.inf]
  u_max: [.inf, .inf]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
controller:
  escape: horizon
