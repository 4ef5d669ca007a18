# fcl: tvcbf shapes as FCL geometry and FCL's signed distance, the ground truth of the harnesses and the tests.
find_package(fcl 0.7 REQUIRED)
tvcbf_module(fcl SOURCES fcl_geometry.cc MODULES geometry PUBLIC_LIBS fcl)
tvcbf_test(fcl_distance_test SOURCES test/distance_test.cc MODULES fcl)  # SignedDistance vs closed forms
