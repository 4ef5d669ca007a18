# Rectangle at v_o = -8 m/s (row 2): TVCBF, k = 1, b = 4, egocentric (robot-frame) measurements
name: rectangle_fast_ego
description: "Rectangle at v_o = -8 m/s (row 2): TVCBF, k = 1, b = 4, egocentric (robot-frame) measurements"
dt: 0.01
plant_substeps: 10
duration: 35.0
seed: 1
robot:
  start: [-5.0, -0.5, 0.0]
  u_min: [-1.0, -1.0]
  u_max: [1.0, 1.0]
  primitives:
    - {type: sphere, radius: 0.5}
reference:
  type: goal        # P controller u_ref = kp (goal - p)
  goal: [20.0, -0.5, 0.0]
  kp: 2.0
  goal_tolerance: 0.1
obstacles:
  - name: rectangle
    primitives:
      - {type: box, size: [3.0, 0.4, 2.0]}
    motion:
      type: constant_velocity
      position: [5.0, 0.0, 0.0]
      velocity: [-8.0, 0.0, 0.0]
sensor:
  noise_std: 0.05   # N(0, 0.05): standard deviation 0.05 m on x and y
  frame: robot
estimator:
  type: kalman
  process_noise: 0.1
  initial_velocity_std: 5.0
controller:
  type: tvcbf
  gamma: 1.0
  beta: 1.03
  k: 1.0
  b: 4.0
