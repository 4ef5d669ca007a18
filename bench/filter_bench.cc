// One safety-filter tick: estimator update + one-step prediction, psi_D, s_a,
// alpha* and gradients for every pair, and the QP (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tvcbf/estimation/pose_ekf.h"

#include "filter_cases.h"

namespace {

void BM_FilterTick(benchmark::State& state, tvcbf::testing::FilterCase (*make)()) {
  tvcbf::testing::FilterCase fc = make();
  int relaxed = 0, fallback = 0;
  long ticks = 0;
  for (auto _ : state) {
    // Restart the encounter periodically so every timed tick is a real one.
    if (ticks++ % 300 == 0) {
      state.PauseTiming();
      fc = make();
      state.ResumeTiming();
    }
    const tvcbf::FilterOutput& out = fc.Tick();
    relaxed += out.status == tvcbf::FilterStatus::kRelaxed;
    fallback += out.status == tvcbf::FilterStatus::kFallback;
    benchmark::DoNotOptimize(out.u.data());
  }
  state.counters["relaxed_fraction"] = benchmark::Counter(relaxed, benchmark::Counter::kAvgIterations);
  state.counters["fallback_fraction"] = benchmark::Counter(fallback, benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_FilterTick, rectangle_1x1_2inputs, &tvcbf::testing::RectangleCase);
tvcbf::testing::FilterCase ArmCase() { return tvcbf::testing::ArmSizedCase(); }
BENCHMARK_CAPTURE(BM_FilterTick, arm_7x2_7inputs, &ArmCase);

// The escape (controller.escape: horizon) on the pinch of 3, 8 and 16
// spheres: the cost of a tick of the pinch's encounter (relaxed ticks plan
// over the candidates), and counters for the escape's alpha* solves per
// relaxed tick (mean and max).
void BM_PinchTick(benchmark::State& state) {
  const auto mode = state.range(1) ? tvcbf::EscapeMode::kHorizon : tvcbf::EscapeMode::kNone;
  const int num = static_cast<int>(state.range(0));
  tvcbf::testing::FilterCase fc = tvcbf::testing::PinchCase(mode, num);
  long ticks = 0, relaxed = 0, solves = 0, max_solves = 0;
  for (auto _ : state) {
    if (ticks++ % 60 == 0) {  // 0.6 s encounters: the QP is relaxed from ~0.4 s on
      state.PauseTiming();
      fc = tvcbf::testing::PinchCase(mode, num);
      for (int i = 0; i < 30; ++i) fc.Tick();
      state.ResumeTiming();
    }
    const tvcbf::FilterOutput& out = fc.Tick();
    relaxed += out.status == tvcbf::FilterStatus::kRelaxed;
    solves += out.escape_solves;
    max_solves = std::max<long>(max_solves, out.escape_solves);
    benchmark::DoNotOptimize(out.u.data());
  }
  state.counters["relaxed_fraction"] = benchmark::Counter(relaxed, benchmark::Counter::kAvgIterations);
  state.counters["escape_solves_per_relaxed"] = relaxed ? static_cast<double>(solves) / relaxed : 0.0;
  state.counters["escape_solves_max"] = static_cast<double>(max_solves);
}
BENCHMARK(BM_PinchTick)->ArgsProduct({{3, 8, 16}, {0, 1}})->ArgNames({"obstacles", "escape"});

// The escape's worst case: the planner alone, on a relaxed tick whose
// pruning cannot help (16 boxes in a tight ring around the robot, every
// candidate losing its score late), up to the budget of alpha* solves
// (EscapeSettings::max_solves; 4000 by default). Time per Plan.
void BM_EscapeWorstCase(benchmark::State& state) {
  tvcbf::EscapeSettings es;
  es.mode = tvcbf::EscapeMode::kHorizon;
  es.max_solves = static_cast<int>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  std::vector<tvcbf::EscapeObstacle> obs;
  std::vector<tvcbf::ObstacleState> states;
  for (int j = 0; j < 16; ++j) {
    const double a = 2 * 3.14159265358979323846 * j / 16;
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
    obs.push_back({{tvcbf::Shape::Box({0.3, 0.5, 1.0})}, {tvcbf::Pose()}, 1.03});
    tvcbf::ObstacleState s;
    s.X_WO = tvcbf::Pose(3.0 * d, Eigen::Matrix3d::Identity());
    s.v_WO = -0.5 * d;
    s.w_WO = Eigen::Vector3d(0, 0, 1.0);
    states.push_back(s);
  }
  std::vector<tvcbf::RobotPrimitiveState> robot(n == 2 ? 1 : 7);
  std::vector<tvcbf::Shape> shapes;
  for (size_t i = 0; i < robot.size(); ++i) {
    shapes.push_back(tvcbf::Shape::Capsule(0.08, 0.2));
    robot[i].state.X_WR = tvcbf::Pose(Eigen::Vector3d(0, 0, 0.05 * i), Eigen::Matrix3d::Identity());
    robot[i].J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n);
    for (int c = 0; c < n; ++c) robot[i].J(c % 3, c) = 0.2;
  }
  tvcbf::EscapePlanner planner(n, es, shapes, obs, {}, 1.03, tvcbf::ScalingSettings{});
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -1), hi = Eigen::VectorXd::Constant(n, 1);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, n);
  const Eigen::VectorXd l = Eigen::VectorXd::Zero(1);
  int solves = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner.Plan(robot, states, u, C, l, 1, lo, hi));
    solves = planner.solves();
  }
  state.counters["solves"] = solves;
}
BENCHMARK(BM_EscapeWorstCase)->ArgsProduct({{1000, 4000, 1000000}, {2, 7}})->ArgNames({"budget", "inputs"})
    ->Unit(benchmark::kMicrosecond);

// One pose-EKF measurement update (prediction to the sample time included),
// as the FR3 tick runs it once per motion-capture sample per obstacle.
void BM_PoseEkfUpdate(benchmark::State& state) {
  tvcbf::PoseEkf ekf{tvcbf::PoseEkfSettings{}};
  double t = 0;
  ekf.Initialize(t, Eigen::Vector3d(0.5, 0.1, 0.3), Eigen::Vector4d(1, 0, 0, 0));
  long accepted = 0;
  for (auto _ : state) {
    t += 0.005;
    const Eigen::Vector3d p(0.5 + 0.2 * t, 0.1, 0.3);
    const Eigen::Vector4d q(std::cos(0.25 * t), std::sin(0.25 * t), 0, 0);
    accepted += ekf.Update(t, p, q) == tvcbf::MeasurementStatus::kAccepted;
    benchmark::DoNotOptimize(ekf.covariance().data());
  }
  state.counters["accepted_fraction"] = benchmark::Counter(accepted, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PoseEkfUpdate);

// The pose EKF's prediction to a later time (the control tick's estimate).
void BM_PoseEkfPredict(benchmark::State& state) {
  tvcbf::PoseEkf ekf{tvcbf::PoseEkfSettings{}};
  ekf.Initialize(0, Eigen::Vector3d(0.5, 0.1, 0.3), Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector3d(0.2, 0, 0),
                 Eigen::Vector3d(0.3, 0.1, 0));
  for (auto _ : state) {
    auto e = ekf.PredictAt(0.01);
    benchmark::DoNotOptimize(e);
  }
}
BENCHMARK(BM_PoseEkfPredict);

}  // namespace

BENCHMARK_MAIN();
