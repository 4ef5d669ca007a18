# malformed: a NaN in a quaternion
name: primitive_quaternion_nan
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: box, size: [1, 2, 3], quaternion: [.nan, 0, 0, 0]}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
