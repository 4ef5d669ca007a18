# malformed: a polytope whose rows span only the xy plane (unbounded along z)
name: polytope_flat
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: polytope, A: [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], b: [1, 1, 1, 1]}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
