# malformed: a padded polygon robot primitive without its parameters: the type is rejected first, saying why
name: robot_primitive_padded_polygon_no_params
duration: 0.1
robot:
  primitives:
    - {type: padded_polygon}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
