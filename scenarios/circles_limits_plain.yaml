# Moving circles with U = [-1, 1]^2: TVCBF without inflation (b = 0)
name: circles_limits_plain
description: "Moving circles with U = [-1, 1]^2: TVCBF without inflation (b = 0)"
dt: 0.01            # control period (docs/scenarios.md: why 10 ms)
plant_substeps: 10  # the plant and the collision check at 1 ms
duration: 5.0
seed: 1
robot:
  start: [-5.0, -0.5, 0.0]
  u_min: [-1.0, -1.0]
  u_max: [1.0, 1.0]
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
estimator:
  type: truth
controller:
  type: tvcbf
  gamma: 3.0        # the paper's Method section states no gamma; 3 is the smallest of 1, 2, 3, 5, 10 at which
                    # its three Method-section claims hold over 100 seeds (docs/experiments.md, "gamma")
  beta: 1.03
  k: 0.0
  b: 0.0
