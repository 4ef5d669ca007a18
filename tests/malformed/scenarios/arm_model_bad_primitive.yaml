# malformed: a robot file with a negative capsule radius
name: arm_model_bad_primitive
duration: 0.05
robot:
  type: arm
  model: models/bad_primitive.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
