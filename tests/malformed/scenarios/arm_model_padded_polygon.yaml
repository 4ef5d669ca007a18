# malformed: a robot file whose second primitive is a padded polygon (no FCL form)
name: arm_model_padded_polygon
duration: 0.05
robot:
  type: arm
  model: models/padded_polygon.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
