# malformed: the planar MPC on an arm
name: arm_controller_mpc
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/collision.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
controller:
  type: mpc
