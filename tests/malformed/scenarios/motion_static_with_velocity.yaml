# malformed: a static obstacle given a velocity (type static takes position and quaternion only)
name: motion_static_with_velocity
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: wall
    primitives:
      - {type: box, size: [4.0, 0.2, 1.0]}
    motion: {type: static, position: [0.0, 2.0, 0.0], velocity: [1.0, 0.0, 0.0]}
