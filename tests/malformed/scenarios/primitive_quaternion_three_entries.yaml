# malformed: a quaternion with 3 entries
name: primitive_quaternion_three_entries
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: box, size: [1, 2, 3], quaternion: [1, 0, 0]}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
