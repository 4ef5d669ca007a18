# malformed: a floating-point value for an integer field
name: plant_substeps_float
duration: 0.1
plant_substeps: 10.0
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
