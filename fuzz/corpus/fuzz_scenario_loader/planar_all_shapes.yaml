name: all_shapes
dt: 0.02
plant_substeps: 2
duration: 1.0
seed: 18446744073709551615
robot:
  start: [-2, 0, 0]
  u_min: [-.inf, -1]
  u_max: [.inf, 1]
  primitives:
    - {type: capsule, radius: 0.2, length: 0.5, offset: [0.1, 0, 0]}
    - {type: cylinder, radius: 0.2, length: 0.3, offset: [0, 0.1, 0]}
reference: {type: constant, u: [1, 0]}
obstacles:
  - name: cone
    primitives: [{type: cone, height: 1, half_angle: 0.5, position: [0, 0, 0], quaternion: [1, 0, 0, 1]}]
    motion: {type: sinusoid, position: [2, 0, 0], amplitude: [0, 1, 0], frequency: 0.5, phase: 0.1}
  - primitives:
      - {type: ellipsoid, semi_axes: [1, 0.5, 0.25]}
      - {type: box, size: [1, 2, 3], position: [0, 1, 0]}
      - type: polytope
        A: [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
        b: [1, 1, 1, 1, 1, 1]
    motion: {type: waypoints, times: [0, 1, 2], points: [[3, 0, 0], [3, 1, 0], [3, 2, 0]], angular_velocity: [0, 0, 1]}
sensor: {noise_std: 0.01, frame: robot, rate: 50}
estimator: {type: truth, gate_chi2: 9, predict_steps: 0}
controller: {type: tvcbf, gamma: 2, beta: 1.05, k: 1, b: 0.5, dhdt: finite_difference, danger: exact, inflation: whole_constraint, relaxation_weight: 1e4}
