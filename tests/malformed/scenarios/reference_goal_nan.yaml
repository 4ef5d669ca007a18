# malformed: a NaN entry in the goal
name: reference_goal_nan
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
reference:
  type: goal
  goal: [10.0, .nan, 0.0]
