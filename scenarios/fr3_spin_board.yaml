# FR3 at its nominal pose under the board of fr3_board_top.yaml (0.9 x 0.6 x
# 0.02 m) held at its start, 0.65 m above the wrist, tumbling at 1.5 rad/s about
# the world y axis (its edges sweep down to 0.95 m): docs/spinning.md. The
# board is estimated by the pose EKF, so its angular velocity is an estimate.
# TVCBF, k = 3, b = 2.5 as the paper's board runs.
name: fr3_spin_board
description: "FR3 under a board tumbling at 1.5 rad/s about y, 0.65 m above the wrist (docs/spinning.md): TVCBF, k = 3, b = 2.5"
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
    motion:   # held in place, tumbling about the world y axis
      type: constant_velocity
      position: [0.35, 0.0, 1.4]
      velocity: [0.0, 0.0, 0.0]
      angular_velocity: [0.0, 1.5, 0.0]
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
