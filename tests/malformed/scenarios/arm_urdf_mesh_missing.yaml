# malformed: the URDF's collision mesh does not exist
name: arm_urdf_mesh_missing
duration: 0.05
robot:
  type: arm
  model: models/missing_mesh.urdf
  qbar: [0.0]
estimator:
  type: truth
