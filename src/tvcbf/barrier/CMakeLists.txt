# barrier: the time-varying barrier of one pair (s_a inflation, psi_D, dh/dt).
tvcbf_module(barrier SOURCES barrier.cc states.cc MODULES collision estimation)  # states: ObstacleState from estimates, planar robots
tvcbf_test(barrier_test SOURCES test/barrier_test.cc MODULES barrier)
tvcbf_test(barrier_far_field_test SOURCES test/far_field_test.cc MODULES barrier)  # docs/spinning.md: class_k, rotation = clearance
tvcbf_test(barrier_pose_test SOURCES test/barrier_pose_test.cc MODULES barrier)  # the pose danger modes (6-D k-ellipsoid)
tvcbf_test(barrier_states_test SOURCES test/states_test.cc MODULES barrier)  # ObstacleStateFrom, PlanarRobotStates
