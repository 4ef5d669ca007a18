# malformed: the pose EKF with a planar robot and a negative orientation noise
name: planar_pose_ekf_rotation_noise_negative
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
sensor:
  rotation_noise_std: -0.1
estimator:
  type: pose_ekf
