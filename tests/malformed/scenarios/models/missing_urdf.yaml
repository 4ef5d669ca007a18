# the URDF does not exist
urdf: nothere.urdf
base_link: fr3_link0
tip_link: fr3_hand_tcp
primitives:
  - {link: fr3_link1, type: sphere, radius: 0.1}
