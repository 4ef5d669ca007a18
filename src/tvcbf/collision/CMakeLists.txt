# collision: alpha* (minimum uniform scaling) with exact pose gradients; conic IPM and support ray cast.
tvcbf_module(collision SOURCES conic_ipm.cc support_raycast.cc closed_form.cc scaling.cc MODULES geometry)
tvcbf_test(scaling_test SOURCES test/scaling_test.cc MODULES collision)
tvcbf_test(scaling_fcl_test SOURCES test/scaling_fcl_test.cc MODULES collision fcl)
tvcbf_test(scaling_alloc_test SOURCES test/scaling_alloc_test.cc MODULES collision ALLOC)
tvcbf_test(support_raycast_test SOURCES test/support_raycast_test.cc MODULES collision)
tvcbf_test(closed_form_test SOURCES test/closed_form_test.cc MODULES collision fcl)
tvcbf_test(closed_form_review_test SOURCES test/closed_form_review_test.cc MODULES collision)  # review: degenerate closed-form cases
