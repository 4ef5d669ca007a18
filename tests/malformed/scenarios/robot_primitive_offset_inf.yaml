# malformed: an infinite entry in a robot primitive offset
name: robot_primitive_offset_inf
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5, offset: [0.1, 0.0, .inf]}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
