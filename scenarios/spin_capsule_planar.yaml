# Planar robot passing a capsule (radius 0.2 m, segment 2.6 m) spinning at
# -2 rad/s about z, its centre 3.5 m below the path (its ends pass 2.0 m from
# it): docs/spinning.md. A capsule's torque arm is its half-length, so under
# rotation: full it has the bar's alpha-proportional rotational term.
name: spin_capsule_planar
description: "Planar robot passing a capsule (R 0.2, L 2.6) spinning at -2 rad/s, centre 3.5 m from the path (docs/spinning.md)"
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
  - name: capsule
    primitives:
      - {type: capsule, radius: 0.2, length: 2.6}
    motion:
      type: constant_velocity
      position: [3.0, -4.0, 0.0]
      velocity: [0.0, 0.0, 0.0]
      angular_velocity: [0.0, 0.0, -2.0]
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
