# malformed: two semi-axes
name: ellipsoid_semi_axes_two_entries
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: ellipsoid, semi_axes: [1.0, 1.0]}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
