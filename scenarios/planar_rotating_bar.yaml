# A planar robot passing a long thin rotating bar whose orientation is measured with 5 degrees of noise
# (pose_ekf; 5 mm position noise, so the orientation error dominates). Study of controller.danger
# (docs/safety.md, "Orientation uncertainty"): run with --set controller.danger=paper and =pose.
name: planar_rotating_bar
description: "Planar robot past a 4 m rotating bar, 5 deg orientation noise (pose_ekf): TVCBF, k = 2"
dt: 0.01
plant_substeps: 10
duration: 14.0
seed: 1
robot:
  start: [-5.0, 0.0, 0.0]
  u_min: [-1.0, -1.0]
  u_max: [1.0, 1.0]
  primitives:
    - {type: sphere, radius: 0.3}
reference:
  type: goal
  goal: [5.0, 0.0, 0.0]
  kp: 1.0
  goal_tolerance: 0.1
obstacles:
  - name: bar
    primitives:
      - {type: box, size: [4.0, 0.1, 1.0]}   # long and thin: 2 m lever arm for the orientation error
    motion:
      type: constant_velocity
      position: [0.0, 1.2, 0.0]
      quaternion: [1.0, 0.0, 0.0, 0.0]
      angular_velocity: [0.0, 0.0, -0.4]  # rad/s about z (clockwise): the lower end sweeps across the path towards the robot
sensor:
  noise_std: 0.005            # m on x and y
  rotation_noise_std: 0.0873  # rad (5 degrees), about z (planar world)
  frame: world
estimator:
  type: pose_ekf
  process_noise: 0.1          # m^2/s^3
  angular_process_noise: 0.1  # rad^2/s^3 (about z)
  initial_velocity_std: 1.0
  initial_angular_velocity_std: 1.0
controller:
  type: tvcbf
  gamma: 1.0
  beta: 1.03
  k: 2.0
  b: 0.0
  danger: paper               # --set controller.danger=pose for the orientation-aware psi_D
