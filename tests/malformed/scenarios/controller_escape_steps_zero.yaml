# malformed: escape_steps below its range
name: controller_escape_steps_zero
duration: 0.1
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
controller:
  escape: horizon
  escape_speed: 2.0
  escape_steps: 0
