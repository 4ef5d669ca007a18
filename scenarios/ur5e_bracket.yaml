# UR5e-class arm avoiding a mesh obstacle: an L-shaped bracket
# (models/obstacles/bracket.stl, made by scripts/make_obstacle_meshes.py)
# rising towards the tool from the lower front left on the path of
# ur5e_two_boxes' box_left. The controller sees the bracket's convex hull (a
# polytope that fills the L's inner corner); the ground truth (FCL) uses the
# mesh itself, and summary.json's max_hull_gap reports how much farther the
# mesh was than the hull. --set controller.type=none collides.
name: ur5e_bracket
description: "UR5e-class arm avoiding an L-shaped bracket (a mesh, its convex hull for the controller): TVCBF, k = 3, b = 1"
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
  - name: bracket     # +y side of the tool
    primitives: [{type: mesh, file: ../models/obstacles/bracket.stl, quaternion: [0.7071067811865476, 0.7071067811865476, 0, 0]}]
    motion:   # rising from the lower front left towards the tool at 0.6 m/s, holding 1 s, going back
      type: waypoints
      times: [0.0, 0.5, 1.47, 2.47, 3.44]
      points: [[-0.74, 0.4417, 0.15], [-0.74, 0.4417, 0.15], [-0.49, 0.0117, 0.45], [-0.49, 0.0117, 0.45], [-0.74, 0.4417, 0.15]]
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
