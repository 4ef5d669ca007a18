# malformed: a polytope with fewer than 4 rows
name: polytope_three_rows
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: polytope, A: [[1, 0, 0], [-1, 0, 0], [0, 1, 0]], b: [1, 1, 1]}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
