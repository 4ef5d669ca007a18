# malformed: a mapping where the obstacles list belongs
name: obstacles_is_map
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles: {ball: 1}
