# malformed: an infinite phase
name: motion_sinusoid_phase_inf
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
      phase: .inf
