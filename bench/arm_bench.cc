// The FR3 experiments' whole control tick (docs/benchmarks.md): the pose-EKF
// updates with the motion-capture measurements of the period, the one-step
// prediction, forward kinematics and the Jacobian of every primitive, psi_D,
// s_a, alpha* and gradients for every primitive x obstacle pair, and the QP.
// Each benchmark replays the tick inputs of one closed-loop run of the
// scenario file (kinematic plant) through a fresh ArmController.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "tvcbf/io/robot_file.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/query/robot_scaling.h"
#include "tvcbf/sim/arm_sim.h"

#ifndef TVCBF_SOURCE_DIR
#define TVCBF_SOURCE_DIR "."
#endif

namespace {

void BM_ArmTick(benchmark::State& state, const char* scenario_name, std::vector<std::string> overrides = {}) {
  const std::string file = std::string(TVCBF_SOURCE_DIR) + "/scenarios/" + scenario_name + ".yaml";
  const tvcbf::sim::Scenario scenario = tvcbf::io::LoadScenario(file, overrides);
  tvcbf::sim::RunOptions options;
  options.record_inputs = true;
  const tvcbf::sim::RunResult run = tvcbf::sim::RunScenario(scenario, options);
  auto controller = std::make_unique<tvcbf::sim::ArmController>(scenario);
  size_t i = 0;
  long relaxed = 0;
  for (auto _ : state) {
    const tvcbf::FilterOutput& out = controller->Step(run.arm_inputs[i]);
    relaxed += out.status == tvcbf::FilterStatus::kRelaxed;
    benchmark::DoNotOptimize(out.u.data());
    if (++i == run.arm_inputs.size()) {
      // The estimators only move forward in time: restart the run.
      state.PauseTiming();
      i = 0;
      controller = std::make_unique<tvcbf::sim::ArmController>(scenario);
      state.ResumeTiming();
    }
  }
  state.counters["pairs"] = controller->num_pairs();
  state.counters["self_pairs"] = static_cast<double>(controller->filter().config().self_pairs.size());
  state.counters["ticks_per_run"] = static_cast<double>(run.arm_inputs.size());
  state.counters["relaxed_fraction"] = benchmark::Counter(static_cast<double>(relaxed), benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_ArmTick, fr3_board_top, "fr3_board_top");
BENCHMARK_CAPTURE(BM_ArmTick, fr3_board_behind, "fr3_board_behind");
BENCHMARK_CAPTURE(BM_ArmTick, fr3_two_boxes, "fr3_two_boxes");
BENCHMARK_CAPTURE(BM_ArmTick, fr3_board_top_plain, "fr3_board_top_plain");
// The UR5e from its URDF (capsules, a mesh-hull wrist, self-collision rows).
BENCHMARK_CAPTURE(BM_ArmTick, ur5e_board_top, "ur5e_board_top");
BENCHMARK_CAPTURE(BM_ArmTick, ur5e_two_boxes, "ur5e_two_boxes");
BENCHMARK_CAPTURE(BM_ArmTick, ur5e_bracket, "ur5e_bracket");
BENCHMARK_CAPTURE(BM_ArmTick, fr3_clutter, "fr3_clutter");
// The same without the estimator's share (the true obstacle poses, no pose
// EKF: 50 obstacles x 2 motion-capture updates per tick in fr3_clutter).
BENCHMARK_CAPTURE(BM_ArmTick, fr3_clutter_truth, "fr3_clutter", std::vector<std::string>{"estimator.type=truth"});

// The all-pairs query (docs/arm.md): FK + alpha*, h and d alpha*/dq of every FR3
// primitive x N boxes and spheres around the arm.
void BM_Fr3AllPairs(benchmark::State& state) {
  using namespace tvcbf;
  const RobotModel model = io::LoadRobotFile(std::string(TVCBF_SOURCE_DIR) + "/models/fr3/collision.yaml");
  RobotData data(model);
  const int n = static_cast<int>(state.range(0));
  std::vector<Shape> obstacles;
  std::vector<Pose> X_WO;
  for (int j = 0; j < n; ++j) {
    const double a = 2 * M_PI * j / n;
    obstacles.push_back(j % 2 ? Shape::Sphere(0.08) : Shape::Box({0.2, 0.15, 0.1}));
    X_WO.emplace_back(Eigen::Vector3d(0.3 + 0.5 * std::cos(a), 0.5 * std::sin(a), 0.2 + 0.6 * (j % 3) / 2.0),
                      ExpSO3(Eigen::Vector3d(0.3 * j, 0.1, 0)));
  }
  RobotScalingData out(model, n);
  Eigen::VectorXd q(7);
  q << 0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4;
  for (auto _ : state) {
    q[0] += 1e-6;
    ForwardKinematics(model, data, q);
    ComputeRobotScalings(model, data, obstacles, X_WO, RobotScalingSettings{}, out);
    benchmark::DoNotOptimize(out.pairs.back().dalpha_dq.data());
  }
  state.counters["pairs"] = static_cast<double>(out.pairs.size());
}
BENCHMARK(BM_Fr3AllPairs)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
