# Collision model of the Franka Research 3 for tvcbf: the primitives the
# paper's authors attached to the FR3 (facts.md section 3). Loaded by
# src/tvcbf/io/robot_file.h (LoadRobotFile); schema:
#
#   urdf:       the robot description, relative to this file
#   base_link:  first link of the chain (its frame is placed at base_pose)
#   tip_link:   last link of the chain (the chain is the URDF path base -> tip)
#   base_pose:  optional {position: [x, y, z], quaternion: [w, x, y, z]},
#               the base link in the world (default: identity)
#   primitives: list of {name (optional), link, type, <shape parameters>,
#               position, quaternion (optional, [w, x, y, z])}; the pose is
#               X_LP, the primitive's body frame in the link frame.
#
# The authors give each capsule as a segment along the link z axis, centred
# at the offset. A tvcbf capsule's segment lies along its body x axis, so
# every capsule is rotated by -pi/2 about y (body x -> link z):
# quaternion [cos(-pi/4), 0, sin(-pi/4), 0]. Links 0 to 2 carry no primitive.
urdf: fr3.urdf
base_link: fr3_link0
tip_link: fr3_hand_tcp
primitives:
  - {name: link3, link: fr3_link3, type: capsule, radius: 0.09, length: 0.15, position: [0, 0, -0.145], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
  - {name: link4, link: fr3_link4, type: capsule, radius: 0.09, length: 0.12, position: [0, 0, 0], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
  - {name: link5_a, link: fr3_link5, type: capsule, radius: 0.09, length: 0.10, position: [0, 0, -0.26], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
  - {name: link5_b, link: fr3_link5, type: capsule, radius: 0.055, length: 0.14, position: [0, 0.08, -0.13], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
  - {name: link6, link: fr3_link6, type: capsule, radius: 0.08, length: 0.06, position: [0, 0, -0.03], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
  - {name: link7, link: fr3_link7, type: capsule, radius: 0.07, length: 0.14, position: [0, 0, 0.01], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
  - {name: hand, link: fr3_hand, type: sphere, radius: 0.12, position: [0, 0, 0.04]}
