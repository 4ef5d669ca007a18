# malformed: a cone half-angle >= pi/2
name: cone_half_angle_too_large
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: cone, height: 1.0, half_angle: 1.75}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
