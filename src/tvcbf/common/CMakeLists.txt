# common: preconditions (TVCBF_THROW_UNLESS), the input-error base class, the number formatter, enum name tables.
tvcbf_module(common SOURCES check.cc format.cc statistics.cc PUBLIC_LIBS Eigen3::Eigen)
tvcbf_test(common_test SOURCES test/common_test.cc MODULES common)
