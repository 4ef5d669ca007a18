# FR3 avoiding the board coming down from above (fr3_board_top) with its orientation measured with 5 degrees
# of noise (pose_ekf). Study of controller.danger (docs/safety.md, "Orientation uncertainty"):
# run with --set controller.danger=paper and =pose.
name: fr3_board_top_rotnoise
description: "FR3 avoiding a board from above, 5 deg orientation noise (pose_ekf): TVCBF, k = 3, b = 2.5"
dt: 0.01            # the paper's FR3 loop: 100 Hz
plant_substeps: 10  # plant, motion capture and collision check at 1 kHz
duration: 5.0
seed: 1
plant: kinematic    # --set plant=mujoco for the dynamic plant
robot:
  type: arm
  model: ../models/fr3/collision.yaml
  qbar: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
  kp: 2.0           # u_ref = kp (qbar - q) - kd qdot (1/s)
  kd: 0.1
  lag: 0.03         # kinematic plant: first-order lag of the joint-velocity tracking (s)
  qddot_max: 10.0   # rad/s^2 (facts.md)
  servo_kp: [600, 600, 600, 600, 250, 150, 50]   # MuJoCo joint-velocity servo (Nm/rad)
  servo_kd: [50, 50, 50, 50, 30, 25, 15]         # (Nm s/rad)
  self_collision: false   # the paper's controller has no self-collision rows (docs/robots.md)
obstacles:
  - name: board
    primitives: [{type: box, size: [0.9, 0.6, 0.02]}]
    motion:   # horizontal, coming down onto the wrist at 0.6 m/s, holding 1 s, going back up
      type: waypoints
      times: [0.0, 0.5, 1.5833, 2.5833, 3.6667]
      points: [[0.35, 0.0, 1.4], [0.35, 0.0, 1.4], [0.35, 0.0, 0.75], [0.35, 0.0, 0.75], [0.35, 0.0, 1.4]]
sensor:
  noise_std: 0.001            # motion capture: 1 mm per axis
  rotation_noise_std: 0.0873  # 5 degrees (all axes): the board's tilt is uncertain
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
  danger: paper     # --set controller.danger=pose for the orientation-aware psi_D
