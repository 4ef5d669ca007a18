# malformed: the planar Kalman filter on an arm
name: arm_kalman
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/collision.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: kalman
