# A corridor: two static walls (motion type static) and a capsule spinning
# about z at 1 rad/s beside the robot's path, a two-primitive planar robot
# driving through to the goal (examples/*/walls_and_spinner.*, docs/scenarios.md).
name: walls_spinning_planar
description: "Two-primitive planar robot through a corridor of two static walls past a spinning capsule"
dt: 0.01
plant_substeps: 10
duration: 12.0
seed: 1
robot:
  start: [-5.0, 0.0, 0.0]
  u_min: [-1.5, -1.5]
  u_max: [1.5, 1.5]
  primitives:
    - {type: sphere, radius: 0.3, offset: [0.25, 0.0, 0.0]}
    - {type: sphere, radius: 0.3, offset: [-0.25, 0.0, 0.0]}
reference:
  type: goal
  goal: [6.0, 0.0, 0.0]
  kp: 1.5
  goal_tolerance: 0.1
obstacles:
  - name: wall_north
    primitives:
      - {type: box, size: [14.0, 0.2, 1.0]}
    motion: {type: static, position: [0.5, 2.0, 0.0]}
  - name: wall_south
    primitives:
      - {type: box, size: [14.0, 0.2, 1.0]}
    motion: {type: static, position: [0.5, -2.0, 0.0]}
  - name: spinner
    primitives:
      - {type: capsule, radius: 0.15, length: 1.4}
    motion:
      type: constant_velocity
      position: [1.0, 1.0, 0.0]
      velocity: [0.0, 0.0, 0.0]
      angular_velocity: [0.0, 0.0, 1.0]
sensor:
  noise_std: 0.02
  frame: world
estimator:
  type: kalman      # positions; orientation and angular velocity from the truth
controller:
  type: tvcbf
  k: 1.0
  b: 1.0
  rotation: clearance
