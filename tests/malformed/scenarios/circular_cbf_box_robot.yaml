# malformed: circular_cbf with a box robot
name: circular_cbf_box_robot
duration: 0.1
robot:
  primitives:
    - {type: box, size: [1, 1, 1]}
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
    - {centres: [[0, 0, 0]]}
