// Scaling of the control tick with the number of obstacles N (docs/benchmarks.md,
// "Scaling with obstacles"): the planar robot and the FR3 in a cluttered room of
// N moving obstacles, N in {1, 5, 10, 20, 50, 100, 200}, with the exact culling of
// far pairs on and off (SafetyFilterConfig::cull_far_pairs).
//
// The scenes: the robot, sensor, estimator and controller of
// scenarios/crowd_planar.yaml and scenarios/fr3_clutter.yaml, with their
// obstacles replaced by a reproducible random mix of spheres, capsules and boxes
// (one fixed generator; the N-obstacle set is the first N of the 200-obstacle
// set, and cull on and off see the same set), moving at constant velocity (some
// rotating), placed uniformly in a room around the robot, so that a few are near
// the robot and most are far:
//  - planar: a 20 m x 20 m room centred on the robot's path, 0.2-0.5 m
//    primitives at 0-0.5 m/s; none within 1.5 m of the start.
//  - FR3: a 4.5 m x 5 m x 2 m room (x in [-2, 2.5], y in [-2.5, 2.5], z in
//    [0, 2]), 5-25 cm primitives at 0-0.3 m/s; none whose path comes within
//    5 cm of the arm anywhere on its sweep (q0 -> qbar).
// BM_PlanarFar / BM_ArmFar give the marginal cost of a far obstacle: the
// 10-obstacle room plus 0 to 200 obstacles that stay far (planar 12-25 m from
// the path, FR3 2.5-4 m from the arm). BM_ArmTruthFar: the same FR3 ticks
// with the true obstacle states instead of the pose EKF (the filter's share).
// Each benchmark replays the recorded tick inputs of one closed-loop run of its
// scene (4 s planar, 2 s FR3; recorded with culling on) through a fresh
// controller, one tick per iteration: the planar controller's Step (robot
// primitive states, the filter) and the whole ArmController::Step (pose-EKF
// updates, kinematics and Jacobians, the filter), as bench/planar_bench.cc
// and bench/arm_bench.cc time them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/arm_sim.h"
#include "tvcbf/sim/planar_sim.h"

#ifndef TVCBF_SOURCE_DIR
#define TVCBF_SOURCE_DIR "."
#endif

namespace {

using tvcbf::Pose;
using tvcbf::Shape;
using tvcbf::sim::ObstacleSpec;
using tvcbf::sim::Scenario;

constexpr int kMaxObstacles = 200;

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  Eigen::Vector3d Direction() {  // uniform on the sphere
    const double z = Uniform(-1, 1), phi = Uniform(-M_PI, M_PI), s = std::sqrt(1 - z * z);
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  std::mt19937_64 g_;
};

Shape RandomShape(Rng& rng, int index, double lo, double hi, bool planar) {
  switch (index % 3) {
    case 0: return Shape::Sphere(rng.Uniform(lo, hi));
    case 1: return Shape::Capsule(rng.Uniform(0.6 * lo, 0.6 * hi), rng.Uniform(1.6 * lo, 2.4 * hi));
    default:
      return Shape::Box({rng.Uniform(lo, 2.4 * hi), rng.Uniform(lo, 1.6 * hi), planar ? 1.0 : rng.Uniform(lo, 2 * hi)});
  }
}

Eigen::Vector4d YawQuaternion(double th) { return {std::cos(th / 2), 0, 0, std::sin(th / 2)}; }

/// The planar room: kMaxObstacles obstacles in a 20 m square centred on (0, -0.5).
std::vector<ObstacleSpec> PlanarRoom(const Eigen::Vector3d& start) {
  Rng rng(20240514);
  std::vector<ObstacleSpec> out;
  while (static_cast<int>(out.size()) < kMaxObstacles) {
    ObstacleSpec o;
    const int i = static_cast<int>(out.size());
    o.name = "o" + std::to_string(i);
    o.shapes.push_back(RandomShape(rng, i, 0.2, 0.5, true));
    o.motion.p0 = Eigen::Vector3d(rng.Uniform(-10, 10), rng.Uniform(-10.5, 9.5), 0);
    const double speed = rng.Uniform(0, 0.5), dir = rng.Uniform(-M_PI, M_PI);
    o.motion.velocity = Eigen::Vector3d(speed * std::cos(dir), speed * std::sin(dir), 0);
    o.motion.q0 = YawQuaternion(rng.Uniform(-M_PI, M_PI));
    if (rng.Uniform(0, 1) < 0.4) o.motion.angular_velocity = Eigen::Vector3d(0, 0, rng.Uniform(-1, 1));
    if ((o.motion.p0 - start).norm() < 1.5 + 0.5 + o.shapes[0].bounding_radius()) continue;
    out.push_back(std::move(o));
  }
  return out;
}

/// The FR3 room; obstacles whose path (over `duration`) comes within 5 cm of
/// the arm anywhere on its straight joint-space sweep q0 -> qbar are redrawn.
std::vector<ObstacleSpec> ArmRoom(const Scenario& s, double duration) {
  const tvcbf::RobotModel& model = *s.arm.model;
  tvcbf::RobotData data(model);
  const Eigen::VectorXd q0 = s.arm.q0.size() ? s.arm.q0 : s.arm.qbar;
  std::vector<std::pair<Eigen::Vector3d, double>> arm;  // primitive centres along the sweep, bounding radii
  for (int k = 0; k <= 20; ++k) {
    tvcbf::ForwardKinematics(model, data, q0 + (s.arm.qbar - q0) * (k / 20.0));
    for (int i = 0; i < model.num_primitives(); ++i)
      arm.emplace_back(data.X_WP[static_cast<size_t>(i)].translation(), model.shapes[static_cast<size_t>(i)].bounding_radius());
  }
  Rng rng(20240515);
  std::vector<ObstacleSpec> out;
  while (static_cast<int>(out.size()) < kMaxObstacles) {
    ObstacleSpec o;
    const int i = static_cast<int>(out.size());
    o.name = "o" + std::to_string(i);
    o.shapes.push_back(RandomShape(rng, i, 0.05, 0.25, false));
    o.motion.p0 = Eigen::Vector3d(rng.Uniform(-2, 2.5), rng.Uniform(-2.5, 2.5), rng.Uniform(0, 2));
    o.motion.velocity = rng.Uniform(0, 0.3) * rng.Direction();
    const Eigen::Vector3d axis = rng.Direction();
    const double angle = rng.Uniform(-M_PI, M_PI);
    o.motion.q0 = Eigen::Vector4d(std::cos(angle / 2), std::sin(angle / 2) * axis.x(), std::sin(angle / 2) * axis.y(),
                                  std::sin(angle / 2) * axis.z());
    if (rng.Uniform(0, 1) < 0.4) o.motion.angular_velocity = rng.Uniform(0.3, 1.5) * rng.Direction();
    const double r = o.shapes[0].bounding_radius();
    bool clear = true;
    for (int k = 0; k <= 20 && clear; ++k) {
      const Eigen::Vector3d p = o.motion.p0 + o.motion.velocity * (duration * k / 20.0);
      for (const auto& [c, rc] : arm) clear = clear && (p - c).norm() > r + rc + 0.05;
    }
    if (clear) out.push_back(std::move(o));
  }
  return out;
}

/// Far obstacles only (the marginal cost of a far obstacle): planar 12-25 m from
/// (0, -0.5) (the robot's 4 s path stays within 4 m of it), FR3 2.5-4 m from (0, 0, 0.5);
/// the same shapes and speeds as the rooms.
std::vector<ObstacleSpec> FarRing(bool arm) {
  Rng rng(arm ? 20240517 : 20240516);
  std::vector<ObstacleSpec> out;
  const Eigen::Vector3d centre = arm ? Eigen::Vector3d(0, 0, 0.5) : Eigen::Vector3d(0, -0.5, 0);
  for (int i = 0; i < kMaxObstacles; ++i) {
    ObstacleSpec o;
    o.name = "far" + std::to_string(i);
    o.shapes.push_back(arm ? RandomShape(rng, i, 0.05, 0.25, false) : RandomShape(rng, i, 0.2, 0.5, true));
    Eigen::Vector3d d = rng.Direction();
    if (!arm) d = Eigen::Vector3d(d.x(), d.y(), 0).normalized();
    o.motion.p0 = centre + (arm ? rng.Uniform(2.5, 4.0) : rng.Uniform(12, 25)) * d;
    Eigen::Vector3d v = rng.Direction();
    if (!arm) v = Eigen::Vector3d(v.x(), v.y(), 0).normalized();
    o.motion.velocity = rng.Uniform(0, arm ? 0.3 : 0.5) * v;
    if (rng.Uniform(0, 1) < 0.4) o.motion.angular_velocity = Eigen::Vector3d(0, 0, rng.Uniform(-1, 1));
    out.push_back(std::move(o));
  }
  return out;
}

struct Recorded {
  Scenario scenario;  // culling on
  tvcbf::sim::RunResult run;
};

std::string ScenarioFile(const char* name) { return std::string(TVCBF_SOURCE_DIR) + "/scenarios/" + name + ".yaml"; }

/// The scene with the first n room obstacles (then the first `far` far ones) and
/// its recorded run (cached: the benchmark library calls a benchmark function
/// several times).
const Recorded& Scene(bool arm, int n, int far = 0) {
  static std::map<std::tuple<bool, int, int>, std::unique_ptr<Recorded>> cache;
  auto& slot = cache[{arm, n, far}];
  if (!slot) {
    slot = std::make_unique<Recorded>();
    Scenario s;
    std::vector<ObstacleSpec> room;
    if (arm) {
      s = tvcbf::io::LoadScenario(ScenarioFile("fr3_clutter"), {"duration=2.0"});
      room = ArmRoom(s, s.duration);
    } else {
      s = tvcbf::io::LoadScenario(ScenarioFile("crowd_planar"), {"duration=4.0"});
      s.robot.start = Eigen::Vector3d(-2, -0.5, 0);
      s.reference.goal = Eigen::Vector3d(8, -0.5, 0);
      room = PlanarRoom(s.robot.start);
    }
    s.controller.cull_far_pairs = true;
    s.obstacles.assign(room.begin(), room.begin() + n);
    const std::vector<ObstacleSpec> ring = FarRing(arm);
    s.obstacles.insert(s.obstacles.end(), ring.begin(), ring.begin() + far);
    s.name = std::string(arm ? "fr3" : "planar") + "_clutter_" + std::to_string(n) + "_" + std::to_string(far);
    tvcbf::sim::RunOptions options;
    options.record_inputs = true;
    slot->run = tvcbf::sim::RunScenario(s, options);
    slot->scenario = std::move(s);
  }
  return *slot;
}

Scenario WithCulling(Scenario s, bool cull) {
  s.controller.cull_far_pairs = cull;
  return s;
}

void PlanarTick(benchmark::State& state, int n, int far) {
  const Recorded& rec = Scene(false, n, far);
  const Scenario s = WithCulling(rec.scenario, state.range(1) != 0);
  auto controller = tvcbf::sim::MakeController(s);
  tvcbf::sim::ControllerOutput out;
  out.values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(controller->value_names().size()));
  const auto& inputs = rec.run.inputs;
  size_t i = 0;
  long relaxed = 0;
  for (auto _ : state) {
    controller->Step(inputs[i], &out);
    relaxed += out.status == "relaxed";
    benchmark::DoNotOptimize(out.u.data());
    if (++i == inputs.size()) i = 0;
  }
  state.counters["obstacles"] = n + far;
  state.counters["pairs"] = static_cast<double>(out.values.size());
  state.counters["ticks_per_run"] = static_cast<double>(inputs.size());
  state.counters["relaxed_fraction"] = benchmark::Counter(static_cast<double>(relaxed), benchmark::Counter::kAvgIterations);
  state.counters["run_min_distance"] = rec.run.summary.min_distance;
}

void ArmTick(benchmark::State& state, int n, int far, bool true_states = false) {
  const Recorded& rec = Scene(true, n, far);
  Scenario s = WithCulling(rec.scenario, state.range(1) != 0);
  // The filter's share alone: the recorded true obstacle states in place of
  // the pose EKF (whose two updates per obstacle per tick dominate a far
  // obstacle's cost on the FR3).
  if (true_states) s.estimator.type = tvcbf::sim::EstimatorType::kTruth;
  auto controller = std::make_unique<tvcbf::sim::ArmController>(s);
  const auto& inputs = rec.run.arm_inputs;
  size_t i = 0;
  long relaxed = 0, culled = 0;
  for (auto _ : state) {
    const tvcbf::FilterOutput& out = controller->Step(inputs[i]);
    relaxed += out.status == tvcbf::FilterStatus::kRelaxed;
    culled += out.num_culled;
    benchmark::DoNotOptimize(out.u.data());
    if (++i == inputs.size()) {
      // The estimators only move forward in time: restart the run.
      state.PauseTiming();
      i = 0;
      controller = std::make_unique<tvcbf::sim::ArmController>(s);
      state.ResumeTiming();
    }
  }
  state.counters["obstacles"] = n + far;
  state.counters["pairs"] = controller->num_pairs();
  state.counters["culled_per_tick"] = benchmark::Counter(static_cast<double>(culled), benchmark::Counter::kAvgIterations);
  state.counters["ticks_per_run"] = static_cast<double>(inputs.size());
  state.counters["relaxed_fraction"] = benchmark::Counter(static_cast<double>(relaxed), benchmark::Counter::kAvgIterations);
  state.counters["run_min_distance"] = rec.run.summary.min_distance;
}

// The room: N obstacles (a few near, most far).
void BM_PlanarClutter(benchmark::State& state) { PlanarTick(state, static_cast<int>(state.range(0)), 0); }
void BM_ArmClutter(benchmark::State& state) { ArmTick(state, static_cast<int>(state.range(0)), 0); }
// The marginal cost of a far obstacle: the 10-obstacle room plus `far` far ones.
void BM_PlanarFar(benchmark::State& state) { PlanarTick(state, 10, static_cast<int>(state.range(0))); }
void BM_ArmFar(benchmark::State& state) { ArmTick(state, 10, static_cast<int>(state.range(0))); }
void BM_ArmTruthFar(benchmark::State& state) { ArmTick(state, 10, static_cast<int>(state.range(0)), true); }

void Sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "cull"});
  for (int cull : {1, 0})
    for (int n : {1, 5, 10, 20, 50, 100, 200}) b->Args({n, cull});
}

void FarSizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"far", "cull"});
  for (int cull : {1, 0})
    for (int far : {0, 50, 100, 200}) b->Args({far, cull});
}

BENCHMARK(BM_PlanarClutter)->Apply(Sizes);
BENCHMARK(BM_ArmClutter)->Apply(Sizes);
BENCHMARK(BM_PlanarFar)->Apply(FarSizes);
BENCHMARK(BM_ArmFar)->Apply(FarSizes);
BENCHMARK(BM_ArmTruthFar)->Apply(FarSizes);

}  // namespace

BENCHMARK_MAIN();
