# malformed: a list where the motion mapping belongs
name: motion_is_list
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion: [1, 2]
