# Moving circles: the time-invariant diffOpt CBF (dh/dt = 0), U = {u_x >= 0}, exact obstacle state
name: circles_static
description: "Moving circles: the time-invariant diffOpt CBF (dh/dt = 0), U = {u_x >= 0}, exact obstacle state"
dt: 0.01            # control period (docs/scenarios.md: why 10 ms)
plant_substeps: 10  # the plant and the collision check at 1 ms
duration: 5.0
seed: 1
robot:
  start: [-5.0, -0.5, 0.0]
  u_min: [0.0, -.inf]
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
estimator:
  type: truth
controller:
  type: tvcbf
  gamma: 3.0        # the paper's Method section states no gamma; 3 is the smallest of 1, 2, 3, 5, 10 at which
                    # its three Method-section claims hold over 100 seeds (docs/experiments.md, "gamma")
  beta: 1.03
  k: 0.0
  b: 0.0
  dhdt: static
