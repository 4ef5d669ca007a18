# qp: DenseQp, a dense strictly convex QP solver with an explicit status.
tvcbf_module(qp SOURCES dense_qp.cc MODULES common)
tvcbf_test(dense_qp_test SOURCES test/dense_qp_test.cc MODULES qp)
tvcbf_test(dense_qp_alloc_test SOURCES test/dense_qp_alloc_test.cc MODULES qp ALLOC)
