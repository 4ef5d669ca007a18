name: arm
plant: mujoco
robot:
  type: arm
  model: ../models/fr3/collision.yaml
  qbar: [0.0, -0.78, 0.0, -2.35, 0.0, 1.57, 0.78]
  kp: 2.0
  servo_kp: 400
estimator: {type: pose_ekf}
