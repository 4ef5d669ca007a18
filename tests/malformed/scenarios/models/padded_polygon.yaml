# a padded polygon as the second primitive (valid in a robot file, but it has no FCL form)
urdf: ../../../../models/fr3/fr3.urdf
base_link: fr3_link0
tip_link: fr3_hand_tcp
primitives:
  - {name: upper, link: fr3_link1, type: capsule, radius: 0.1, length: 0.2}
  - {name: plate, link: fr3_link2, type: padded_polygon, C: [[1, 0], [-1, 0], [0, 1], [0, -1]], d: [0.1, 0.1, 0.1, 0.1], radius: 0.02}
