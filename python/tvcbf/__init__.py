"""tvcbf: time-varying control barrier functions from differentiable optimisation.

Python bindings of the tvcbf C++ library (numpy arrays in and out):

Geometry and collision (tvcbf/geometry, tvcbf/collision)
    Pose, exp_so3, Shape (Shape.sphere, .capsule, .cylinder, .cone, .ellipsoid,
    .ellipsoid_from_matrix, .box, .polytope, .padded_polygon; support, gauge,
    bounding_radius, type_name), ScalingSettings, ScalingResult,
    compute_scaling(A, X_A, B, X_B, scale_A=1, scale_B=1, method="raycast"|"ipm");
    distance(A, X_A, B, X_B) -> SignedDistanceResult (FCL ground truth:
    signed distance and witness points).

Barrier and safety filter (tvcbf/barrier, tvcbf/filter)
    BarrierParams, ObstacleState, PrimitiveState, PairOptions, PairBarrier,
    evaluate_pair, class_k (the row's kappa(h), docs/spinning.md),
    danger_position, approach_speed; QpSettings,
    SafetyFilterConfig (self_pairs=[(a, b), ...], self_gamma, self_beta for
    self-collision rows), ObstacleModel, RobotPrimitiveState, SafetyFilter
    (step(robot, obstacles, u_ref[, u_min, u_max]) -> FilterOutput with
    pairs and self: list[SelfPairBarrier]).

Estimation (tvcbf/estimation)
    CvKalmanSettings, CvKalmanEstimate, CvKalmanFilter; PoseEkfSettings,
    PoseEstimate, PoseEkf.

Robots and kinematics (tvcbf/io, tvcbf/kinematics; docs/quickstart.md)
    load_robot(path, base_link="", tip_link="", package_dirs=[],
    fuse_capsules=True, hull_max_faces=32, use_ros_package_path=True) ->
    RobotModel from a URDF or a robot YAML file; load_urdf_robot(...) ->
    UrdfRobot (model, sources: list[CollisionSource]), parse_urdf_robot(xml,
    ...), load_robot_file(yaml), load_srdf_disabled_collisions(srdf),
    self_collision_pairs(model, q, margin=0.01, disabled=[]);
    RobotData(model), forward_kinematics(model, data, q), primitive_poses,
    primitive_jacobian(model, data, i) -> (6, nq), frame_jacobian,
    point_jacobian, joint_inertia_diagonal(model, data);
    compute_robot_scalings(model, data, obstacles, poses, beta=1.03) ->
    list[RobotObstaclePair] (alpha*, h, dalpha_dq = grad^T J, pose gradients),
    scaling_joint_gradient(model, data, i, grad) -> d alpha*/dq.

Meshes and convex hulls (tvcbf/io/mesh_file.h, tvcbf/hull)
    load_mesh(path, scale=[1, 1, 1]) -> (vertices (n, 3), triangles (m, 3)),
    convex_hull_polytope(points (n, 3), max_faces=32) -> HullPolytope (shape,
    p_MC, hull_facets, approximated, hausdorff).

Scenarios (docs/scenarios.md)
    load_scenario(file, overrides=[]) -> Scenario (.with_seed(s)), run_scenario(scenario) ->
    RunResult (columns, data (rows, cols), qp_status, status, summary dict),
    run_summary(scenario) -> the summary dict only;
    sweep(file, grid={path: [values]}, seeds=N, client=None) -> (points,
    runs) pandas DataFrames, locally or on a dask.distributed Client
    (docs/cluster.md).

Conventions: positions in metres, world frame; quaternions [w, x, y, z]; pose
derivatives [d/dp, d/dtheta] with world-frame small rotations. Enumerations are
strings ("analytic", "solved", ...). Array attributes return copies; assign
the whole attribute to change it. Invalid arguments raise ValueError with the
C++ library's message, which names the field, e.g.
"sphere.radius must be finite and > 0, got -1". Every input error of the
library (a parameter, a YAML field, a URDF, a mesh) raises InputError, a
ValueError subclass; scenario and robot-file problems raise its subclasses
ScenarioError / RobotFileError.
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
    SignedDistanceResult,
    distance,
    # barrier and filter
    BarrierParams,
    ObstacleState,
    PrimitiveState,
    PairOptions,
    PairBarrier,
    evaluate_pair,
    class_k,
    danger_position,
    approach_speed,
    QpSettings,
    SafetyFilterConfig,
    ObstacleModel,
    RobotPrimitiveState,
    planar_robot_states,
    SelfPairBarrier,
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
    RobotObstaclePair,
    compute_robot_scalings,
    scaling_joint_gradient,
    load_robot,
    load_urdf_robot,
    parse_urdf_robot,
    UrdfRobot,
    CollisionSource,
    load_robot_file,
    load_srdf_disabled_collisions,
    self_collision_pairs,
    joint_inertia_diagonal,
    forward_kinematics,
    primitive_poses,
    primitive_jacobian,
    frame_jacobian,
    point_jacobian,
    # meshes and convex hulls
    load_mesh,
    HullPolytope,
    convex_hull_polytope,
    # scenarios
    Scenario,
    RunResult,
    load_scenario,
    run_scenario,
    run_summary,
)
from ._sweep import sweep  # noqa: E402 (pure Python; pandas, and dask.distributed with a client)

__all__ = [name for name in dir() if not name.startswith("_")]
