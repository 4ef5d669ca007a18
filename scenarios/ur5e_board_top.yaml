# UR5e-class arm avoiding a board coming down from above onto the wrist (the FR3 board experiment A on a second arm): TVCBF, k = 3, b = 2.5
#
# The arm (models/ur5e/ur5e.urdf, base at the world origin) holds the home
# pose q = (0, -pi/2, pi/2, -pi/2, -pi/2, 0): upper arm straight up, forearm
# along -x, the tool hanging down. Standard-DH forward kinematics (numpy) at
# that pose, world frame (m):
#   elbow (ur5e_link3)        (0, 0, 0.5875)
#   wrist 1 (ur5e_link4)      (-0.3922, -0.1333, 0.5875)
#   wrist 2 (ur5e_link5)      (-0.4919, -0.1333, 0.5875)
#   tool0 (flange, z down)    (-0.4919, -0.1333, 0.4879)
# The tops of the collision primitives: elbow sphere (upper_arm_cap0) 0.6475,
# forearm 0.6375, wrist 1 and wrist 2 0.6325; the wrist 3 mesh reaches
# z = 0.5829.
#
# The board (0.9 x 0.6 x 0.02 m, horizontal, as on the FR3) is centred 4 cm
# beyond the tool in the reach direction, over the wrist: x from -0.98 to
# -0.08, y from -0.43 to 0.17 (the forearm, wrist 1 and wrist 2; the elbow
# sphere, x >= -0.06, stays outside it). It comes down from centre z = 1.4
# (0.75 m clear of the arm) at 0.6 m/s to z = 0.62 (bottom face 0.61). If the
# arm did not move it would touch at centre z = 0.6475 (t = 1.75 s) and end
# 2.75 cm into the forearm and 2.25 cm into wrists 1 and 2 (signed distances
# at the stop: forearm -0.028, wrist1 -0.023, wrist2 -0.023, elbow +0.023,
# wrist3 +0.027 m), so --set controller.type=none collides. An escape exists
# (the paper's Remark 1): of 20,000 random configurations within 0.5 rad of
# home per joint, about 530 have every primitive centre below the board and
# clear it with both shapes scaled by 1.1 (approximate numpy check, the
# wrist 3 mesh taken as its 0.045 x 0.095 m cylinder); stopping 1 cm deeper
# (z = 0.61) leaves about 1 %, 2 cm deeper none.
name: ur5e_board_top
description: "UR5e-class arm avoiding a board coming down from above onto the wrist (the FR3 board experiment A on a second arm): TVCBF, k = 3, b = 2.5"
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
  - name: board
    primitives: [{type: box, size: [0.9, 0.6, 0.02]}]
    motion:   # horizontal, coming down onto the wrist at 0.6 m/s (0.78 m in 1.3 s), holding 1 s, going back up
      type: waypoints
      times: [0.0, 0.5, 1.8, 2.8, 4.1]
      points: [[-0.53, -0.13, 1.4], [-0.53, -0.13, 1.4], [-0.53, -0.13, 0.62], [-0.53, -0.13, 0.62], [-0.53, -0.13, 1.4]]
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
  b: 2.5
