// The planar experiments' control step, per controller (docs/benchmarks.md):
// each benchmark replays the ControllerInputs of one closed-loop run of a
// scenario file (scenarios/, as `tvcbf run` runs it) through a fresh
// controller, one tick per iteration, so the timed work is exactly the
// controller's step over a real encounter (approach, avoidance, goal).
#include <benchmark/benchmark.h>

#include <stdexcept>
#include <string>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/planar_sim.h"

#ifndef TVCBF_SOURCE_DIR
#define TVCBF_SOURCE_DIR "."
#endif

namespace {

void BM_ControlStep(benchmark::State& state, const char* scenario_name) {
  const std::string file = std::string(TVCBF_SOURCE_DIR) + "/scenarios/" + scenario_name + ".yaml";
  const tvcbf::sim::Scenario scenario = tvcbf::io::LoadScenario(file, {});
  tvcbf::sim::RunOptions options;
  options.record_inputs = true;
  const tvcbf::sim::RunResult run = tvcbf::sim::RunScenario(scenario, options);
  auto controller = tvcbf::sim::MakeController(scenario);
  tvcbf::sim::ControllerOutput out;
  out.values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(controller->value_names().size()));
  size_t i = 0;
  long relaxed = 0;
  for (auto _ : state) {
    controller->Step(run.inputs[i], &out);
    relaxed += out.status == "relaxed";
    benchmark::DoNotOptimize(out.u.data());
    if (++i == run.inputs.size()) i = 0;
  }
  state.counters["ticks_per_run"] = static_cast<double>(run.inputs.size());
  state.counters["relaxed_fraction"] = benchmark::Counter(static_cast<double>(relaxed), benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_ControlStep, rectangle_tvcbf, "rectangle_tvcbf");
BENCHMARK_CAPTURE(BM_ControlStep, rectangle_mpc, "rectangle_mpc");
BENCHMARK_CAPTURE(BM_ControlStep, rectangle_fast_world, "rectangle_fast_world");
BENCHMARK_CAPTURE(BM_ControlStep, rectangle_fast_circular, "rectangle_fast_circular");
BENCHMARK_CAPTURE(BM_ControlStep, circles_noise_aware, "circles_noise_aware");
BENCHMARK_CAPTURE(BM_ControlStep, crowd_planar, "crowd_planar");

}  // namespace

BENCHMARK_MAIN();
