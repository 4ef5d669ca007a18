# malformed: a sphere without its radius
name: sphere_radius_missing
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
