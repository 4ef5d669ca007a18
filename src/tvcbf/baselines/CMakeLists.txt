# baselines: the paper's comparisons, the MPC of White et al. 2022 and the circular CBF.
tvcbf_module(baselines SOURCES circular_cbf.cc mpc.cc MODULES filter)
tvcbf_test(mpc_test SOURCES test/mpc_test.cc MODULES baselines fcl ALLOC)
tvcbf_test(circular_cbf_test SOURCES test/circular_cbf_test.cc MODULES baselines)
