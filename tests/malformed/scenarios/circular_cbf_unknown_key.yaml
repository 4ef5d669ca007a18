# malformed: a misspelt circle-cover key
name: circular_cbf_unknown_key
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
controller:
  type: circular_cbf
  circles:
    - {rad: 1, centres: [[0, 0, 0]]}
