name: arm
robot: {type: arm, model: ../models/fr3/fr3.urdf, qbar: 0}
estimator: {type: truth}
