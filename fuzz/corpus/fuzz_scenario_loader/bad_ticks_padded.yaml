name: overrides
duration: 1e300
dt: 1e-300
robot: {primitives: [{type: padded_polygon, C: [[1, 0], [-1, 1], [-1, -1]], d: [1, 1, 1], radius: 0.1}]}
