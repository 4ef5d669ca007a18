# malformed: a padded polygon as the second obstacle primitive (no FCL form)
name: obstacle_primitive_padded_polygon
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
      - {type: padded_polygon, C: [[1, 0], [-1, 0], [0, 1], [0, -1]], d: [1, 1, 1, 1], radius: 0.1}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
