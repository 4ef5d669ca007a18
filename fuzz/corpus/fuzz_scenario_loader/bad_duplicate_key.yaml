name: a
name: b
robot: {primitives: [{type: sphere, radius: 1}]}
