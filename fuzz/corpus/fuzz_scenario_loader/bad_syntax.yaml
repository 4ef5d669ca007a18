name: [unclosed
robot: {primitives: - x
