# malformed: a negative circle radius
name: circular_cbf_radius_negative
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
    - {radius: -1, centres: [[0, 0, 0]]}
