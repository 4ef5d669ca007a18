name: types
dt: "0.01"
plant_substeps: 10.0
seed: -1
robot: {primitives: [{type: sphere, radius: .nan}], start: [1, 2]}
