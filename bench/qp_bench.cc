// Google Benchmark suite for the dense QP solver (tvcbf::DenseQp) alone, on
// safety-filter-shaped problems:
//
//   minimize 1/2 (x - x_nom)^T H (x - x_nom)  s.t.  lb <= x <= ub (input limits),
//                                                   C x >= l     (barrier rows)
//
//   BM_Qp/<n>/<warm|cold>
//       n     2   (3 barrier rows, e.g. a planar single integrator)
//             7   (14 barrier rows, e.g. a 7-joint arm)
//             60  (120 barrier rows)
//       warm  the solver warm-starts each problem from the previous one's
//             active set (a slowly varying sequence, as in a control loop)
//       cold  the same problems, each solved from scratch (warm_start = false)
//
// Each benchmark cycles through a periodic sequence of 200 problems (built
// once before timing) in which the nominal input, the barrier rows and their
// right-hand sides drift smoothly; every problem is feasible (all constraints
// hold at a drifting interior point) and several constraints are active at the
// optimum. Counters: working-set changes and active constraints per solve.

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "tvcbf/qp/dense_qp.h"
#include "tvcbf/qp/test/random_qp.h"

namespace tvcbf {
namespace {

using testing::QpProblem;
using testing::QpRng;

constexpr int kSequence = 200;

std::vector<QpProblem> MakeSequence(int n, int m, std::uint64_t seed) {
  QpRng rng(seed);
  const Eigen::MatrixXd H = n == 2 ? Eigen::MatrixXd(Eigen::Vector2d(1.0, 2.0).asDiagonal())
                                   : testing::RandomSpd(n, rng, 1.0);
  const Eigen::MatrixXd C0 = rng.NormalMatrix(m, n), C1 = 0.3 * rng.NormalMatrix(m, n);
  Eigen::VectorXd slack(m), phase(m), nom_phase(n), feas_phase(n);
  // Margins of the barrier rows at x_feas, relative to the row norm: about a
  // third of them are violated at the nominal input.
  for (int i = 0; i < m; ++i) {
    slack[i] = C0.row(i).norm() * (0.25 + 0.5 * rng.Exponential());
    phase[i] = rng.Uniform(0, 2 * std::numbers::pi);
  }
  for (int j = 0; j < n; ++j) {
    nom_phase[j] = rng.Uniform(0, 2 * std::numbers::pi);
    feas_phase[j] = rng.Uniform(0, 2 * std::numbers::pi);
  }
  std::vector<QpProblem> seq;
  for (int k = 0; k < kSequence; ++k) {
    const double w = 2 * std::numbers::pi * k / kSequence;
    QpProblem P;
    P.H = H;
    Eigen::VectorXd x_nom(n), x_feas(n);
    for (int j = 0; j < n; ++j) {
      x_nom[j] = 1.5 * std::sin(w + nom_phase[j]);
      x_feas[j] = 0.3 * std::sin(w + feas_phase[j]);
    }
    P.g = -H * x_nom;
    P.lb = Eigen::VectorXd::Constant(n, -1.0);
    P.ub = Eigen::VectorXd::Constant(n, 1.0);
    P.C = C0;
    for (int i = 0; i < m; ++i) P.C.row(i) += std::sin(w + phase[i]) * C1.row(i);
    P.l = P.C * x_feas - slack;
    P.u = Eigen::VectorXd::Constant(m, testing::kInf);
    seq.push_back(std::move(P));
  }
  return seq;
}

void RegisterAll() {
  for (const auto& [n, m] : {std::pair{2, 3}, std::pair{7, 14}, std::pair{60, 120}}) {
    auto seq = std::make_shared<const std::vector<QpProblem>>(MakeSequence(n, m, 100 + n));
    for (const bool warm : {true, false}) {
      const std::string name = "BM_Qp/" + std::to_string(n) + (warm ? "/warm" : "/cold");
      benchmark::RegisterBenchmark(name.c_str(), [seq, n, m, warm](benchmark::State& state) {
        QpSettings settings;
        settings.warm_start = warm;
        DenseQp qp(n, m, settings);
        for (int k = 0; k < kSequence; ++k) (*seq)[k].SolveWith(qp);  // prime the warm start
        int k = 0, failures = 0;
        double iterations = 0, active = 0;
        for (auto _ : state) {
          failures += (*seq)[k].SolveWith(qp) != QpStatus::kSolved;
          iterations += qp.result().iterations;
          active += qp.result().num_active;
          benchmark::DoNotOptimize(qp.result().x.data());
          k = (k + 1) % kSequence;
        }
        state.counters["failures"] = failures;
        state.counters["changes_per_solve"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
        state.counters["active_per_solve"] = benchmark::Counter(active, benchmark::Counter::kAvgIterations);
      });
    }
  }
}

}  // namespace
}  // namespace tvcbf

int main(int argc, char** argv) {
  tvcbf::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
