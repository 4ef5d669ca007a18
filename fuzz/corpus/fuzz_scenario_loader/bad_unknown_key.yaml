name: typo
robot: {primitives: [{type: sphere, radus: 1}]}
