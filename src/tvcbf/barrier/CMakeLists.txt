# barrier: the time-varying barrier of one pair (s_a inflation, psi_D, dh/dt).
tvcbf_module(barrier SOURCES barrier.cc MODULES collision)
tvcbf_test(barrier_test SOURCES test/barrier_test.cc MODULES barrier)
