# malformed: an MPC knot spacing larger than the horizon
name: mpc_step_above_horizon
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
  goal: [10.0, 0.0, 0.0]
controller:
  type: mpc
  mpc:
    horizon: 1.0
    step: 2.0
