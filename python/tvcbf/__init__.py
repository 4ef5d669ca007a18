"""tvcbf: time-varying control barrier functions from differentiable optimisation.

Python bindings of the tvcbf C++ library (numpy arrays in and out):

Geometry and collision (tvcbf/geometry, tvcbf/collision)
    Pose, exp_so3, Shape (Shape.sphere, .capsule, .cylinder, .cone, .ellipsoid,
    .ellipsoid_from_matrix, .box, .polytope, .padded_polygon; support, gauge,
    bounding_radius, type_name), ScalingSettings, ScalingResult,
    compute_scaling(A, X_A, B, X_B, scale_A=1, scale_B=1, method="raycast"|"ipm").

Barrier and safety filter (tvcbf/barrier, tvcbf/filter)
    BarrierParams, ObstacleState, PrimitiveState, PairOptions, PairBarrier,
    evaluate_pair, danger_position, approach_speed; QpSettings,
    SafetyFilterConfig, ObstacleModel, RobotPrimitiveState, SafetyFilter
    (step(robot, obstacles, u_ref[, u_min, u_max]) -> FilterOutput).

Estimation (tvcbf/estimation)
    CvKalmanSettings, CvKalmanEstimate, CvKalmanFilter; PoseEkfSettings,
    PoseEstimate, PoseEkf.

Kinematics (tvcbf/kinematics)
    load_robot_file(path) -> RobotModel, RobotData(model),
    forward_kinematics(model, data, q), primitive_poses,
    primitive_jacobian(model, data, i) -> (6, nq), frame_jacobian, point_jacobian.

Scenarios (docs/scenarios.md)
    load_scenario(file, overrides=[]) -> Scenario, run_scenario(scenario) ->
    RunResult (columns, data (rows, cols), qp_status, status, summary dict).

Conventions: positions in metres, world frame; quaternions [w, x, y, z]; pose
derivatives [d/dp, d/dtheta] with world-frame small rotations. Enumerations are
strings ("analytic", "solved", ...). Array attributes return copies; assign
the whole attribute to change it. Invalid arguments raise ValueError with the
C++ library's message, which names the field, e.g.
"sphere.radius must be finite and > 0, got -1"; scenario and robot-file
problems raise ScenarioError / RobotFileError, both ValueError subclasses.
Per-tick calls keep the C++ contract for bad values: statuses such as
"invalid_input" or "rejected_invalid" rather than exceptions.
"""

from ._tvcbf import (
    __version__,
    # errors
    ScenarioError,
    RobotFileError,
    InputError,
    # geometry and collision
    Pose,
    exp_so3,
    Shape,
    ScalingSettings,
    ScalingResult,
    compute_scaling,
    # barrier and filter
    BarrierParams,
    ObstacleState,
    PrimitiveState,
    PairOptions,
    PairBarrier,
    evaluate_pair,
    danger_position,
    approach_speed,
    QpSettings,
    SafetyFilterConfig,
    ObstacleModel,
    RobotPrimitiveState,
    FilterOutput,
    SafetyFilter,
    # estimation
    CvKalmanSettings,
    CvKalmanEstimate,
    CvKalmanFilter,
    PoseEkfSettings,
    PoseEstimate,
    PoseEkf,
    # kinematics
    RobotModel,
    RobotData,
    load_robot_file,
    forward_kinematics,
    primitive_poses,
    primitive_jacobian,
    frame_jacobian,
    point_jacobian,
    # scenarios
    Scenario,
    RunResult,
    load_scenario,
    run_scenario,
)

__all__ = [name for name in dir() if not name.startswith("_")]
