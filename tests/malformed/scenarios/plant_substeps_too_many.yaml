# malformed: more than 10000 plant substeps
name: plant_substeps_too_many
duration: 0.1
plant_substeps: 10001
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
