# malformed: a misspelt motion key
name: motion_unknown_key
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      speed: 1.0
