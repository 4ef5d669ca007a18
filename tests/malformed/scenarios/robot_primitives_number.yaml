# malformed: a number for the primitive list
name: robot_primitives_number
duration: 0.1
robot:
  primitives: 7
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
