# Planar robot passing a 3 m bar spinning at 1.5 rad/s about z whose tips sweep
# across the path (centre 1.2 m from it): the robot must avoid it (docs/spinning.md).
name: spin_bar_close_planar
description: "Planar robot passing a 3 m bar spinning at 1.5 rad/s whose tips sweep across the path (docs/spinning.md)"
dt: 0.01
plant_substeps: 10
duration: 20.0
seed: 1
robot:
  start: [-5.0, -0.5, 0.0]
  u_min: [-1.0, -1.0]
  u_max: [1.0, 1.0]
  primitives:
    - {type: sphere, radius: 0.5}
reference:
  type: goal        # P controller u_ref = kp (goal - p)
  goal: [12.0, -0.5, 0.0]
  kp: 2.0
  goal_tolerance: 0.1
obstacles:
  - name: bar
    primitives:
      - {type: box, size: [3.0, 0.3, 1.0]}
    motion:
      type: constant_velocity
      position: [4.0, 0.7, 0.0]
      velocity: [0.0, 0.0, 0.0]
      angular_velocity: [0.0, 0.0, 1.5]
sensor:
  noise_std: 0.05   # as the paper's rectangle: 0.05 m on x and y
  frame: world
estimator:
  type: kalman      # orientation and angular velocity from the truth
  process_noise: 0.1
  initial_velocity_std: 5.0
controller:
  type: tvcbf
  gamma: 1.0
  beta: 1.03
  k: 1.0
  b: 1.0
