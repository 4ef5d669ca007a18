# malformed: a list where the robot mapping belongs
name: robot_is_list
duration: 0.1
robot: [1, 2]
obstacles:
  - name: ball
    primitives:
      - {type: sphere, radius: 1.0}
    motion:
      position: [5.0, 0.0, 0.0]
      velocity: [-1.0, 0.0, 0.0]
