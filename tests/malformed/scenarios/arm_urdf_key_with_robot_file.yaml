# malformed: base_link is a URDF model's key; a robot file names its chain itself
name: arm_urdf_key_with_robot_file
duration: 0.05
robot:
  type: arm
  model: ../../../models/fr3/collision.yaml
  base_link: fr3_link0
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
estimator:
  type: truth
