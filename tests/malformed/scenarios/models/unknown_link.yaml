# a primitive on a link that is not in the chain
urdf: ../../../../models/fr3/fr3.urdf
base_link: fr3_link0
tip_link: fr3_hand_tcp
primitives:
  - {name: ghost, link: fr3_link99, type: sphere, radius: 0.1}
