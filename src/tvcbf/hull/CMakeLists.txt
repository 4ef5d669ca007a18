# hull: convex hulls of point sets (qhull) and the polytope primitives made of
# them (exact, or a conservative outer approximation within a face budget).
find_package(Qhull REQUIRED)
tvcbf_module(hull SOURCES convex_hull.cc MODULES geometry PRIVATE_LIBS Qhull::qhull_r)
tvcbf_test(convex_hull_test SOURCES test/convex_hull_test.cc MODULES hull fcl collision)
