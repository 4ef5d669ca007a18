# malformed: an arm without qbar
name: arm_qbar_missing
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/collision.yaml
estimator:
  type: truth
