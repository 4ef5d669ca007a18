# malformed: a zero gain
name: reference_kp_zero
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
      velocity: [-1.0, 0.0, 0.0]
reference:
  type: goal
  goal: [1.0, 2.0, 0.0]
  kp: 0
