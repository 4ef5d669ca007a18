# filter: CbfQp and SafetyFilter, the TVCBF-QP over every robot x obstacle primitive pair.
tvcbf_module(filter SOURCES cbf_qp.cc escape.cc safety_filter.cc MODULES barrier qp)
tvcbf_test(cbf_qp_relaxation_test SOURCES test/cbf_qp_relaxation_test.cc MODULES filter)  # the relaxation modes vs a Newton reference
tvcbf_test(safety_filter_test SOURCES test/safety_filter_test.cc test/safety_filter_escape_test.cc MODULES filter kinematics)  # kinematics: the self-collision toy chains; + the escape (planner vs a brute-force reference, pinch)
tvcbf_test(safety_filter_cull_test SOURCES test/safety_filter_cull_test.cc MODULES filter)  # exact culling of far pairs vs the unculled filter
tvcbf_test(safety_filter_cull_review_test SOURCES test/safety_filter_cull_review_test.cc MODULES filter)  # review: adversarial culling scenes
tvcbf_test(safety_filter_alloc_test SOURCES test/safety_filter_alloc_test.cc MODULES filter estimation ALLOC)  # a Kalman-estimated case (tests/filter_cases.h)
