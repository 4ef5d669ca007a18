name: circular
robot: {primitives: [{type: sphere, radius: 0.5}]}
obstacles:
  - primitives: [{type: sphere, radius: 1}]
    motion: {velocity: [-1, 0, 0], position: [4, 0, 0]}
controller:
  type: circular_cbf
  circles: [{radius: 1, centres: [[0, 0, 0]]}]
