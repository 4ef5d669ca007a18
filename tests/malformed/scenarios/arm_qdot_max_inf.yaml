# malformed: an infinite joint velocity limit
name: arm_qdot_max_inf
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/collision.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
  qdot_max: [2.0, 2.0, .inf, 2.0, 2.0, 2.0, 2.0]
estimator:
  type: truth
