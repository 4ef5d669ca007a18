# A pinch (issue 16, docs/safety.md "Pinches: escape"): four spheres converging on the robot from four sides,
# arriving together at t = 1.74 s, each faster than the robot (|u| <= 2). Case 3 of scripts/pinch_study.py.
# The one-step TVCBF-QP becomes infeasible and its least-violating command stays between them:
#   tvcbf run scenarios/pinch_planar.yaml --out out/pinch --set controller.escape=none    -> collides
# controller.escape: horizon scores constant commands over 1 s and leaves through a gap while it is open.
name: pinch_planar
description: "Pinch: four spheres converging on the robot from four sides; TVCBF with controller.escape: horizon"
dt: 0.01
plant_substeps: 10
duration: 3.237
seed: 1
robot:
  start: [0.0, 0.0, 0.0]
  u_min: [-2.0, -2.0]
  u_max: [2.0, 2.0]
  primitives:
    - {type: sphere, radius: 0.5}
reference:
  type: constant
  u: [0.0, 0.0]
estimator:
  type: truth
controller:
  type: tvcbf
  gamma: 1.0
  beta: 1.03
  k: 0.0
  b: 1.0
  escape: horizon   # none: the one-step relaxation (collides here); horizon: docs/safety_filter.md, "Escape"
obstacles:
  - name: o0
    primitives: [{type: sphere, radius: 0.740}]
    motion:
      type: constant_velocity
      position: [1.4333, -3.5200, 0.0]
      velocity: [-0.8253, 2.0267, 0.0]
  - name: o1
    primitives: [{type: sphere, radius: 0.696}]
    motion:
      type: constant_velocity
      position: [6.0162, 0.3308, 0.0]
      velocity: [-3.4639, -0.1905, 0.0]
  - name: o2
    primitives: [{type: sphere, radius: 0.869}]
    motion:
      type: constant_velocity
      position: [-1.6353, 4.6927, 0.0]
      velocity: [0.9415, -2.7019, 0.0]
  - name: o3
    primitives: [{type: sphere, radius: 0.848}]
    motion:
      type: constant_velocity
      position: [-3.4672, -2.8067, 0.0]
      velocity: [1.9963, 1.6160, 0.0]
