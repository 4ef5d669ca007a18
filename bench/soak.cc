// tvcbf_soak: long runs of the control loops (docs/safety.md, "Long runs").
//
//   tvcbf_soak [--loop planar|arm|both] [--ticks N] [--out FILE]
//
// Each loop runs N control ticks (default 10^6) of sensor -> estimator ->
// TVCBF-QP -> plant against an obstacle that keeps coming back (a sinusoid),
// with sensor faults on (1 % outliers of 10 sigma under the Mahalanobis gate,
// a 0.5 s dropout every 100 s; the loop injects them itself, no delay). It
// checks, over the whole run:
//   - no heap allocation in the tick loop (operator new and, outside the
//     sanitizers, malloc and its relatives: tests/alloc_hooks.h),
//   - every command and barrier value finite, every command inside U,
//   - no drift of the controller's step time: the median of the last window
//     of 10^5 ticks is within 25 % (+ 0.5 us) of the first window's,
//   - the robot is never struck (h at the true poses stays >= 0 for the
//     planar loop; for the arm, alpha* >= 1 at the true poses).
// It prints one JSON object per loop (and writes them to FILE) and exits 1 if
// any check fails, 2 on bad arguments.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "alloc_hooks.h"
#include "tvcbf/collision/scaling.h"
#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/arm_sim.h"
#include "tvcbf/sim/planar_sim.h"
#include "tvcbf/sim/sensor_faults.h"

namespace {

using namespace tvcbf;
using Clock = std::chrono::steady_clock;

constexpr int kWindow = 100000;

struct Result {
  std::string loop;
  long ticks = 0;
  long allocations = 0;
  long non_finite = 0;       // ticks with a non-finite command or barrier value
  long outside_bounds = 0;   // ticks with a command outside U
  double min_h_true = INFINITY;
  double min_alpha_true = INFINITY;
  std::vector<double> window_medians;  // us
  std::map<std::string, long> status_counts;
  sim::internal::MeasurementCounts measurements;
  double wall_s = 0;
  bool drift_ok = false, ok = false;
};

double Median(std::vector<float>::const_iterator a, std::vector<float>::const_iterator b) {
  std::vector<float> v(a, b);
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void Finish(Result* r, const std::vector<float>& us) {
  for (long w = 0; w + kWindow <= static_cast<long>(us.size()); w += kWindow) {
    r->window_medians.push_back(Median(us.begin() + w, us.begin() + w + kWindow));
  }
  if (r->window_medians.empty() && !us.empty()) r->window_medians.push_back(Median(us.begin(), us.end()));
  const double first = r->window_medians.front(), last = r->window_medians.back();
  r->drift_ok = last <= 1.25 * first + 0.5;
}

template <typename U>
bool Within(const Eigen::MatrixBase<U>& u, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  return ((u.array() >= lo.array() - 1e-9) && (u.array() <= hi.array() + 1e-9)).all();
}

// ---------------------------------------------------------------- planar

Result Planar(const std::string& source, long ticks) {
  // The moving-circle robot (R = 0.5) holding (0, -0.5) under a P reference,
  // an obstacle circle (R = 1.5) sweeping x in [-6, 6] through it every 5 s.
  const sim::Scenario s = io::LoadScenario(
      source + "/scenarios/circles_noise_aware.yaml",
      {"robot.u_min=[-3, -3]", "robot.u_max=[3, 3]", "reference={type: goal, goal: [0, -0.5, 0], kp: 1.0}",
       "obstacles.0.motion={type: sinusoid, position: [0, 0, 0], amplitude: [6, 0, 0], frequency: 0.1,"
       " phase: 1.5707963267948966}",
       "sensor.noise_std=0.05", "sensor.outlier_probability=0.01", "sensor.outlier_sigma=10",
       "estimator.gate_chi2=16.27", "estimator.process_noise=5.0", "controller.k=2.0", "controller.b=1.0"});
  Result r;
  r.loop = "planar";
  r.ticks = ticks;
  std::unique_ptr<sim::Controller> controller = sim::MakeController(s);
  CvKalmanSettings ks;
  const double sig = s.sensor.noise_std;
  ks.measurement_covariance = Eigen::Vector3d(sig * sig, sig * sig, 1e-6).asDiagonal();
  const double q = s.estimator.process_noise;
  ks.process_noise_density = Eigen::Vector3d(q, q, 1e-6 * q).asDiagonal();
  ks.initial_velocity_std = s.estimator.initial_velocity_std;
  ks.gate_chi2 = s.estimator.gate_chi2;
  CvKalmanFilter kf(ks);
  sim::SensorSpec faults_spec = s.sensor;
  sim::internal::SensorFaults faults(faults_spec, s.dt, s.seed);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Shape& robot_shape = s.robot.shapes[0];
  const Shape& obstacle_shape = s.obstacles[0].shapes[0];
  ScalingSettings scaling;

  sim::ControllerInput in;
  in.obstacles.resize(1);
  in.u_ref = Eigen::VectorXd::Zero(2);
  sim::ControllerOutput out;
  out.values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(controller->value_names().size()));
  Eigen::Vector3d p = s.reference.goal, v = Eigen::Vector3d::Zero();
  std::vector<float> us(static_cast<size_t>(ticks));
  const Eigen::VectorXd lo = s.robot.u_min, hi = s.robot.u_max;
  long ok = 0, relaxed = 0, other = 0;

  const auto wall0 = Clock::now();
  g_allocations = 0;
  g_counting = true;
  for (long i = 0; i < ticks; ++i) {
    const double t = static_cast<double>(i) * s.dt;
    const sim::MotionState truth = sim::Evaluate(s.obstacles[0].motion, t);
    // Ground truth.
    const ScalingResult sr = ComputeScaling(robot_shape, Pose(p, Eigen::Matrix3d::Identity()), obstacle_shape,
                                            truth.X_WO, scaling);
    const double h_true = sr.ok() ? sr.alpha - s.controller.params.beta : -INFINITY;
    r.min_h_true = std::min(r.min_h_true, h_true);
    // Sensor with faults; a 0.5 s dropout every 100 s.
    const Eigen::Vector3d outlier = faults.Outlier(true);
    const Eigen::Vector3d z = truth.X_WO.translation() + Eigen::Vector3d(sig * normal(rng), sig * normal(rng), 0) + outlier;
    ++r.measurements.taken;
    if (std::fmod(t, 100.0) >= 50.0 && std::fmod(t, 100.0) < 50.5) {
      ++r.measurements.dropped;
    } else {
      r.measurements.outliers += outlier.squaredNorm() > 0;  // delivered outliers, as in the arm loop
      r.measurements.Count(kf.Update(t, z));
    }
    // Estimate one tick ahead.
    ObstacleState& o = in.obstacles[0];
    const auto e = kf.PredictAt(t + s.dt);
    if (e) {
      o.X_WO = Pose(e->position(), Eigen::Matrix3d::Identity());
      o.v_WO = e->velocity();
      o.Sigma_p = e->position_covariance();
    }
    o.fd_dt = s.dt;
    o.X_WO_next = Pose(o.X_WO.translation() + s.dt * o.v_WO, Eigen::Matrix3d::Identity());
    in.p_robot = p;
    in.v_robot = v;
    in.u_ref = (s.reference.kp * (s.reference.goal - p)).head<2>();
    const auto t0 = Clock::now();
    controller->Step(in, &out);
    const auto t1 = Clock::now();
    us[static_cast<size_t>(i)] = std::chrono::duration<float, std::micro>(t1 - t0).count();
    if (!out.u.allFinite() || !out.values.allFinite()) ++r.non_finite;
    if (!Within(out.u, lo, hi)) ++r.outside_bounds;
    if (out.status == "ok") ++ok; else if (out.status == "relaxed") ++relaxed; else ++other;
    v = Eigen::Vector3d(out.u.x(), out.u.y(), 0);
    if (!v.allFinite()) v.setZero();
    p += s.dt * v;
  }
  g_counting = false;
  r.allocations = g_allocations.load();
  r.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  r.status_counts = {{"ok", ok}, {"relaxed", relaxed}, {"other", other}};
  Finish(&r, us);
  r.ok = r.allocations == 0 && r.non_finite == 0 && r.outside_bounds == 0 && r.drift_ok && r.min_h_true >= 0;
  return r;
}

// ---------------------------------------------------------------- arm

Result Arm(const std::string& source, long ticks) {
  // The FR3 holding qbar under the board of fr3_board_top, which now bobs
  // between 0.75 m (its closest stop in the experiment) and 1.35 m at 0.2 Hz.
  const sim::Scenario s = io::LoadScenario(
      source + "/scenarios/fr3_board_top.yaml",
      {"obstacles.0.motion={type: sinusoid, position: [0.35, 0.0, 1.05], amplitude: [0, 0, 0.3], frequency: 0.2,"
       " phase: 1.5707963267948966}",
       "sensor.outlier_probability=0.01", "sensor.outlier_sigma=10", "estimator.gate_chi2=22.46"});
  Result r;
  r.loop = "arm";
  r.ticks = ticks;
  sim::ArmController controller(s);
  std::unique_ptr<sim::ArmPlant> plant = sim::MakeKinematicArmPlant(s);
  sim::internal::SensorFaults faults(s.sensor, s.dt, s.seed);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const RobotModel& model = *s.arm.model;
  RobotData truth_data(model);
  ScalingSettings scaling;
  const int n = model.chain.nq();
  const Eigen::VectorXd lo = -s.arm.qdot_max, hi = s.arm.qdot_max;
  sim::ArmTickInput in;
  in.truth.resize(1);
  in.measurements.reserve(16);
  in.q = plant->q();
  in.qdot = plant->qdot();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  std::vector<float> us(static_cast<size_t>(ticks));
  const double mocap = 1.0 / s.sensor.rate;
  const int per_tick = static_cast<int>(std::lround(s.dt / mocap));
  const double h = s.dt / s.plant_substeps;
  long ok = 0, relaxed = 0, other = 0;

  const auto wall0 = Clock::now();
  g_allocations = 0;
  g_counting = true;
  for (long i = 0; i < ticks; ++i) {
    const double t = static_cast<double>(i) * s.dt;
    in.truth[0] = sim::Evaluate(s.obstacles[0].motion, t);
    // Ground truth: alpha* of every primitive against the board.
    ForwardKinematics(model, truth_data, plant->q());
    for (int k = 0; k < model.num_primitives(); ++k) {
      const ScalingResult sr = ComputeScaling(model.shapes[k], truth_data.X_WP[k], s.obstacles[0].shapes[0],
                                              in.truth[0].X_WO, scaling);
      const double a = sr.ok() ? sr.alpha : 0.0;
      r.min_alpha_true = std::min(r.min_alpha_true, a);
      r.min_h_true = std::min(r.min_h_true, a - s.controller.params.beta);
    }
    // Motion capture at 200 Hz: the measurements of (t - dt, t].
    in.measurements.clear();
    for (int m = per_tick - 1; m >= 0; --m) {
      const double tm = t - m * mocap;
      if (tm < 0) continue;
      const sim::MotionState ms = sim::Evaluate(s.obstacles[0].motion, tm);
      sim::PoseMeasurement z;
      z.t = tm;
      const Eigen::Vector3d outlier = faults.Outlier(false);
      z.p = ms.X_WO.translation() + s.sensor.noise_std * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) + outlier;
      const Eigen::Vector3d dth =
          s.sensor.rotation_noise_std * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      const Eigen::Quaterniond qz(ExpSO3(dth) * ms.X_WO.rotation());
      z.q = Eigen::Vector4d(qz.w(), qz.x(), qz.y(), qz.z());
      ++r.measurements.taken;
      if (std::fmod(tm, 100.0) >= 50.0 && std::fmod(tm, 100.0) < 50.5) {
        ++r.measurements.dropped;
        continue;
      }
      r.measurements.outliers += outlier.squaredNorm() > 0;
      in.measurements.push_back(z);
    }
    in.t = t;
    in.q = plant->q();
    in.qdot = plant->qdot();
    const auto t0 = Clock::now();
    const FilterOutput& f = controller.Step(in);
    const auto t1 = Clock::now();
    us[static_cast<size_t>(i)] = std::chrono::duration<float, std::micro>(t1 - t0).count();
    bool finite = f.u.allFinite();
    for (int k = 0; k < f.num_pairs; ++k) finite = finite && std::isfinite(f.pairs[k].h);
    if (!finite) ++r.non_finite;
    if (!Within(f.u, lo, hi)) ++r.outside_bounds;
    if (f.status == FilterStatus::kOk) ++ok; else if (f.status == FilterStatus::kRelaxed) ++relaxed; else ++other;
    if (f.u.allFinite()) u = f.u; else u.setZero();
    for (int k = 0; k < s.plant_substeps; ++k) plant->Step(h, u);
  }
  g_counting = false;
  r.allocations = g_allocations.load();
  r.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  const sim::internal::MeasurementCounts& c = controller.measurement_counts();
  r.measurements.delivered = c.delivered;
  r.measurements.accepted = c.accepted;
  r.measurements.rejected_outlier = c.rejected_outlier;
  r.measurements.rejected_invalid = c.rejected_invalid;
  r.status_counts = {{"ok", ok}, {"relaxed", relaxed}, {"other", other}};
  Finish(&r, us);
  r.ok = r.allocations == 0 && r.non_finite == 0 && r.outside_bounds == 0 && r.drift_ok && r.min_alpha_true >= 1;
  return r;
}

std::string Json(const Result& r) {
  std::ostringstream os;
  os.precision(6);
  os << "{\"loop\": \"" << r.loop << "\", \"ticks\": " << r.ticks << ", \"ok\": " << (r.ok ? "true" : "false")
     << ", \"allocations_in_loop\": " << r.allocations << ", \"non_finite_ticks\": " << r.non_finite
     << ", \"ticks_outside_U\": " << r.outside_bounds << ", \"min_h_true\": " << r.min_h_true;
  if (std::isfinite(r.min_alpha_true)) os << ", \"min_alpha_true\": " << r.min_alpha_true;
  os << ", \"step_time_us_window_medians\": [";
  for (size_t i = 0; i < r.window_medians.size(); ++i) os << (i ? ", " : "") << r.window_medians[i];
  os << "], \"drift_ok\": " << (r.drift_ok ? "true" : "false") << ", \"status_counts\": {";
  bool first = true;
  for (const auto& [k, v] : r.status_counts) {
    os << (first ? "" : ", ") << "\"" << k << "\": " << v;
    first = false;
  }
  os << "}, \"measurement_counts\": {";
  first = true;
  for (const auto& [k, v] : r.measurements.ToMap()) {
    os << (first ? "" : ", ") << "\"" << k << "\": " << v;
    first = false;
  }
  os << "}, \"wall_time_s\": " << r.wall_s << "}";
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string loop = "both", out_file;
  long ticks = 1000000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "tvcbf_soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--loop") {
      loop = value();
      if (loop != "planar" && loop != "arm" && loop != "both") {
        std::fprintf(stderr, "tvcbf_soak: --loop must be planar, arm or both, got %s\n", loop.c_str());
        return 2;
      }
    } else if (a == "--ticks") {
      const std::string v = value();
      char* end = nullptr;
      ticks = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || ticks < 1 || ticks > 100000000) {
        std::fprintf(stderr, "tvcbf_soak: --ticks must be an integer in [1, 1e8], got %s\n", v.c_str());
        return 2;
      }
    } else if (a == "--out") {
      out_file = value();
    } else {
      std::fprintf(stderr, "tvcbf_soak: unknown argument %s (usage: tvcbf_soak [--loop planar|arm|both] [--ticks N] [--out FILE])\n",
                   a.c_str());
      return 2;
    }
  }
  std::vector<Result> results;
  try {
    if (loop != "arm") results.push_back(Planar(TVCBF_SOURCE_DIR, ticks));
    if (loop != "planar") results.push_back(Arm(TVCBF_SOURCE_DIR, ticks));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tvcbf_soak: %s\n", e.what());
    return 1;
  }
  std::string all = "[\n";
  bool ok = true;
  for (size_t i = 0; i < results.size(); ++i) {
    all += "  " + Json(results[i]) + (i + 1 < results.size() ? ",\n" : "\n");
    ok = ok && results[i].ok;
  }
  all += "]\n";
  std::fputs(all.c_str(), stdout);
  if (!out_file.empty()) {
    std::ofstream f(out_file);
    f << all;
    if (!f) {
      std::fprintf(stderr, "tvcbf_soak: cannot write %s\n", out_file.c_str());
      return 1;
    }
  }
  return ok ? 0 : 1;
}
