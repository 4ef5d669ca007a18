# malformed: tip_link is not a link of the URDF
name: arm_urdf_tip_unknown
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/fr3.urdf
  base_link: fr3_link0
  tip_link: fr3_gripper
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
