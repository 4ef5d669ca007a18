# malformed: an obstacle entry that is a number
name: obstacle_is_number
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - 1
