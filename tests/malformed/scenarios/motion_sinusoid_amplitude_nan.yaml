# malformed: a NaN sinusoid amplitude
name: motion_sinusoid_amplitude_nan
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
      position: [5.0, 0.0, 0.0]
      amplitude: [0.0, .nan, 0.0]
      frequency: 0.5
