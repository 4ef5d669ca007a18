# UR5e-class arm avoiding two boxes rising from the lower front sides (the FR3 two-box experiment C on a second arm): TVCBF, k = 3, b = 1
#
# The arm (models/ur5e/ur5e.urdf, base at the world origin) holds the home
# pose q = (0, -pi/2, pi/2, -pi/2, -pi/2, 0); standard-DH forward kinematics
# (numpy) at that pose, world frame (m): wrist 1 (ur5e_link4) at
# (-0.3922, -0.1333, 0.5875), wrist 2 (ur5e_link5) at (-0.4919, -0.1333,
# 0.5875), tool0 (the flange, z down) at (-0.4919, -0.1333, 0.4879); the
# wrist 3 housing (mesh, radius 0.045) spans z 0.4879 to 0.5829 around the
# vertical line x = -0.4919, y = -0.1333, and the wrist 1 and 2 capsules
# (radius 0.045) hang down to z = 0.5425. The arm reaches along -x: "front"
# is -x here.
#
# Two boxes 0.23 x 0.25 x 0.21 m (as on the FR3) start below, in front of and
# either side of the tool, (-0.74, -0.1333 +- 0.575, 0.15), and rise at
# 0.6 m/s (0.581 m in 0.968 s) to (-0.49, -0.1333 +- 0.145, 0.45), one on
# each side of the wrist 3 housing: their inner faces stop 2.5 cm inside it
# (y = -0.1333 +- 0.02), their tops (z = 0.555) 1.25 cm above the bottoms of
# the wrist 1 and 2 capsules. If the arm did not move they would touch it at
# 94 % of the rise (t = 1.41 s) and end at signed distances wrist3 -0.025,
# wrist2 -0.007, wrist1 -0.012 / -0.007, forearm -0.017 (the +y box) m, so
# --set controller.type=none collides. At the start both are 0.47 m clear.
# About 35 % of random configurations within 0.5 rad of home per joint clear
# both stopped boxes with the shapes scaled by 1.1 (approximate numpy check).
name: ur5e_two_boxes
description: "UR5e-class arm avoiding two boxes rising from the lower front sides (the FR3 two-box experiment C on a second arm): TVCBF, k = 3, b = 1"
dt: 0.01            # 100 Hz, as the FR3 loop
plant_substeps: 10  # plant, motion capture and collision check at 1 kHz
duration: 5.0
seed: 1
plant: kinematic    # --set plant=mujoco for the dynamic plant
robot:
  type: arm
  model: ../models/ur5e/ur5e.urdf   # chain and collision elements from the URDF
  base_link: ur5e_base_link
  tip_link: ur5e_tool0
  qbar: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]   # home
  kp: 2.0           # u_ref = kp (qbar - q) - kd qdot (1/s)
  kd: 0.1
  lag: 0.03         # kinematic plant: first-order lag of the joint-velocity tracking (s)
  # qddot_max and the MuJoCo servo gains are left to their defaults derived from the URDF.
obstacles:
  - name: box_left    # +y side of the tool
    primitives: [{type: box, size: [0.23, 0.25, 0.21]}]
    motion:   # rising from the lower front left towards the tool at 0.6 m/s, holding 1 s, going back
      type: waypoints
      times: [0.0, 0.5, 1.47, 2.47, 3.44]
      points: [[-0.74, 0.4417, 0.15], [-0.74, 0.4417, 0.15], [-0.49, 0.0117, 0.45], [-0.49, 0.0117, 0.45], [-0.74, 0.4417, 0.15]]
  - name: box_right   # -y side of the tool
    primitives: [{type: box, size: [0.23, 0.25, 0.21]}]
    motion:
      type: waypoints
      times: [0.0, 0.5, 1.47, 2.47, 3.44]
      points: [[-0.74, -0.7083, 0.15], [-0.74, -0.7083, 0.15], [-0.49, -0.2783, 0.45], [-0.49, -0.2783, 0.45], [-0.74, -0.7083, 0.15]]
sensor:
  noise_std: 0.001            # motion capture: 1 mm per axis
  rotation_noise_std: 0.0087  # 0.5 degree
  rate: 200                   # Hz
estimator:
  type: pose_ekf
  process_noise: 2.0          # m^2/s^3 (the paths start and stop)
  angular_process_noise: 0.5  # rad^2/s^3
  initial_velocity_std: 1.0
  initial_angular_velocity_std: 1.0
  predict_steps: 1            # predicted one control step ahead (the paper's Q-EKF)
controller:
  type: tvcbf
  gamma: 1.0
  beta: 1.03
  k: 3.0
  b: 1.0
