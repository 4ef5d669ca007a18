# malformed: an unknown motion type
name: motion_type_unknown
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      type: teleport
