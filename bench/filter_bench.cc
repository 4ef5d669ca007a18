// One safety-filter tick: estimator update + one-step prediction, psi_D, s_a,
// alpha* and gradients for every pair, and the QP (docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <cmath>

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
