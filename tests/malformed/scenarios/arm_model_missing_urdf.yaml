# malformed: a robot file whose URDF does not exist
name: arm_model_missing_urdf
duration: 0.05
robot:
  type: arm
  model: models/missing_urdf.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
