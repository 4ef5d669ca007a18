# malformed: the MuJoCo plant with a planar robot
name: plant_mujoco_planar
duration: 0.1
plant: mujoco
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
