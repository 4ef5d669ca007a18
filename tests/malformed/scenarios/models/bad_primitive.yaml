# a capsule with a negative radius
urdf: ../../../../models/fr3/fr3.urdf
base_link: fr3_link0
tip_link: fr3_hand_tcp
primitives:
  - {name: upper, link: fr3_link1, type: capsule, radius: -0.25, length: 0.2}
