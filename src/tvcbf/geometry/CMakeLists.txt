# geometry: poses (X_WB, composition, inverse) and the eight convex primitives.
tvcbf_module(geometry SOURCES pose.cc shape.cc MODULES common)
tvcbf_test(shape_test SOURCES test/shape_test.cc MODULES geometry)
tvcbf_test(pose_test SOURCES test/pose_test.cc MODULES geometry)
