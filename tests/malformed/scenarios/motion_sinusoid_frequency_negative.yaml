# malformed: a negative frequency
name: motion_sinusoid_frequency_negative
duration: 0.1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      type: sinusoid
      frequency: -1.0
