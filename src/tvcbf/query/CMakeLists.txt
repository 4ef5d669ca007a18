# query: alpha* of every robot primitive x obstacle pair with d alpha*/dq (the chain rule grad^T J).
tvcbf_module(query SOURCES robot_scaling.cc MODULES kinematics collision)
tvcbf_test(robot_scaling_test SOURCES test/robot_scaling_test.cc MODULES query io DATA)  # vs finite differences, ComputeScaling, KDL-free
tvcbf_test(robot_scaling_alloc_test SOURCES test/robot_scaling_alloc_test.cc MODULES query io ALLOC DATA)
