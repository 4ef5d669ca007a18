// One safety-filter tick: estimator update + one-step prediction, psi_D, s_a,
// alpha* and gradients for every pair, and the QP (docs/benchmarks.md).
#include <benchmark/benchmark.h>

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

}  // namespace

BENCHMARK_MAIN();
