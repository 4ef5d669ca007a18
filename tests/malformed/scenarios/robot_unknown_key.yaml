# malformed: a misspelt robot key
name: robot_unknown_key
duration: 0.1
robot:
  strat: [0.0, 0.0, 0.0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
