# malformed: a zero motion quaternion
name: motion_quaternion_zero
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
      quaternion: [0.0, 0.0, 0.0, 0.0]
