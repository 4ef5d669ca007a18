name: minimal
robot:
  primitives:
    - {type: sphere, radius: 0.5}
