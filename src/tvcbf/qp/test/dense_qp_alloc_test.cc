// Proves that DenseQp::Solve allocates no heap memory after construction, for
// n = 2, 7, 60 and 100, on warm-started sequences, cold solves and every
// failure path, by counting calls to the global allocation functions
// (replaced in alloc_counter.h for this test binary only).
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "tvcbf/qp/dense_qp.h"
#include "tvcbf/qp/test/random_qp.h"
#include "alloc_counter.h"


namespace tvcbf {
namespace {

using testing::QpProblem;
using testing::QpRng;

class DenseQpAllocation : public ::testing::TestWithParam<int> {};

INSTANTIATE_TEST_SUITE_P(Sizes, DenseQpAllocation, ::testing::Values(2, 7, 60, 100),
                         [](const auto& info) {
                           std::string name = "n";  // (not "n" + ...: GCC 12 -Wrestrict false positive)
                           name += std::to_string(info.param);
                           return name;
                         });

TEST_P(DenseQpAllocation, NoHeapAllocationInSolve) {
  const int n = GetParam(), m = n == 2 ? 3 : 2 * n;
  QpRng rng(7 + n);
  // Everything is built before counting starts.
  std::vector<QpProblem> feasible;
  for (int k = 0; k < 12; ++k) {
    testing::FeasibleOptions o;
    o.p_degenerate = k % 3 == 0 ? 0.3 : 0.0;
    o.p_equality = k % 4 == 0 ? 0.05 : 0.0;
    feasible.push_back(testing::RandomFeasibleQp(n, m, rng, o));
  }
  // Slowly varying copies of one problem (warm starts with small changes).
  std::vector<QpProblem> drift;
  for (int k = 0; k < 12; ++k) {
    QpProblem P = feasible[1];
    P.g += 0.01 * k * rng.NormalVector(n);
    drift.push_back(P);
  }
  const QpProblem infeasible = testing::RandomInfeasibleQp(n, m - 2, 0, rng);
  QpProblem nonconvex = feasible[0];
  nonconvex.H(0, 0) = -1;
  QpProblem bad_size = feasible[0];
  bad_size.g = Eigen::VectorXd::Zero(n + 1);
  QpProblem bad_value = feasible[0];
  bad_value.C(0, 0) = std::numeric_limits<double>::quiet_NaN();
  QpSettings few;
  few.max_iterations = 2;
  QpSettings cold;
  cold.warm_start = false;

  DenseQp qp(n, m), qp_few(n, m, few), qp_cold(n, m, cold);
  DenseQp qp_box(n, 0);
  const Eigen::MatrixXd C0(0, n);
  const Eigen::VectorXd e0(0);

  int solved = 0, statuses = 0;
  double sum = 0;
  g_allocations = 0;
  g_counting = true;
  for (const QpProblem& P : drift) solved += P.SolveWith(qp) == QpStatus::kSolved;
  for (const QpProblem& P : feasible) {
    solved += P.SolveWith(qp) == QpStatus::kSolved;
    solved += P.SolveWith(qp_cold) == QpStatus::kSolved;
    qp.ResetWarmStart();
    solved += P.SolveWith(qp) == QpStatus::kSolved;
    statuses += P.SolveWith(qp_few) == QpStatus::kMaxIterations;
    solved += qp_box.Solve(P.H, P.g, P.lb, P.ub, C0, e0, e0) == QpStatus::kSolved;
    sum += qp.result().objective + qp.result().x.sum();
  }
  statuses += infeasible.SolveWith(qp) == QpStatus::kPrimalInfeasible;
  statuses += nonconvex.SolveWith(qp) == QpStatus::kNonConvex;
  statuses += bad_size.SolveWith(qp) == QpStatus::kInvalidInput;
  statuses += bad_value.SolveWith(qp) == QpStatus::kInvalidInput;
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "n = " << n;
  EXPECT_EQ(solved, 12 + 4 * 12);
  EXPECT_GE(statuses, 4);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace tvcbf
