name: mpc
robot: {primitives: [{type: sphere, radius: 0.5}]}
reference: {type: goal, goal: [5, 0, 0], kp: 1, goal_tolerance: 0.2}
controller:
  type: mpc
  mpc: {horizon: 1.0, step: 0.1, d_risk: 1.5, d_obs: 0.1, w_target: 1, w_effort: 0.1, w_avoid: 10}
