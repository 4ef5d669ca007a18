# Moving circles with N(0, 0.5) position noise, U = R^2: TVCBF on the estimated mean (k = 0)
name: circles_noise_unaware
description: "Moving circles with N(0, 0.5) position noise, U = R^2: TVCBF on the estimated mean (k = 0)"
dt: 0.01            # control period (docs/scenarios.md: why 10 ms)
plant_substeps: 10  # the plant and the collision check at 1 ms
duration: 5.0
seed: 1
robot:
  start: [-5.0, -0.5, 0.0]
  u_min: [-.inf, -.inf]
  u_max: [.inf, .inf]
  primitives:
    - {type: sphere, radius: 0.5}
reference:
  type: constant
  u: [2.0, 0.0]
obstacles:
  - name: circle
    primitives:
      - {type: sphere, radius: 1.5}
    motion:
      type: constant_velocity
      position: [5.0, 0.0, 0.0]
      velocity: [-4.0, 0.0, 0.0]
sensor:
  noise_std: 0.5    # N(0, 0.5): standard deviation 0.5 m on x and y
  frame: world
estimator:
  type: kalman
  process_noise: 0.1
  initial_velocity_std: 5.0
controller:
  type: tvcbf
  gamma: 3.0        # the paper's Method section states no gamma; 3 is the smallest of 1, 2, 3, 5, 10 at which
                    # its three Method-section claims hold over 100 seeds (docs/experiments.md, "gamma")
  beta: 1.03
  k: 0.0
  b: 0.0
