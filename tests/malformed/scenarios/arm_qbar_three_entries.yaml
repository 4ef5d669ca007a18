# malformed: qbar with 3 entries for a 7-joint arm
name: arm_qbar_three_entries
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/collision.yaml
  qbar: [0.0, 0.0, 0.0]
estimator:
  type: truth
