# malformed: a robot primitive takes offset, not position
name: robot_primitive_position
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5, position: [0.0, 0.0, 0.0]}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
