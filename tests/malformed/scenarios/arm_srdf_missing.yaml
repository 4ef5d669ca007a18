# malformed: the SRDF file does not exist
name: arm_srdf_missing
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/fr3.urdf
  base_link: fr3_link0
  tip_link: fr3_hand_tcp
  srdf: models/nothere.srdf
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
