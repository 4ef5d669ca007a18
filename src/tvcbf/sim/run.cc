#include "tvcbf/sim/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/common/statistics.h"
#include "tvcbf/sim/arm_sim.h"
#include "tvcbf/sim/planar_sim.h"
#include "tvcbf/sim/run_loop.h"

namespace tvcbf::sim {

int RunLog::column(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::string> PairNames(const Scenario& s) {
  std::vector<std::string> names;
  for (size_t i = 0; i < RobotShapes(s).size(); ++i) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      for (size_t l = 0; l < s.obstacles[j].shapes.size(); ++l) {
        names.push_back("r" + std::to_string(i) + "_o" + std::to_string(j) + "_p" + std::to_string(l));
      }
    }
  }
  return names;
}

RunResult RunScenario(const Scenario& scenario, const RunOptions& options) {
  Scenario s = scenario;
  CompleteDefaults(&s);
  Validate(s);
  return s.robot_type == RobotType::kArm ? RunArmScenario(s, options) : RunPlanarScenario(s, options);
}

namespace internal {

std::vector<ObstacleModel> ObstacleModels(const Scenario& s) {
  std::vector<ObstacleModel> m;
  for (const ObstacleSpec& o : s.obstacles) m.push_back(ObstacleModel{o.shapes, o.X_OP, std::nullopt});
  return m;
}

SafetyFilterConfig FilterConfigFor(const Scenario& s, int num_inputs, const Eigen::VectorXd& u_min,
                                   const Eigen::VectorXd& u_max) {
  SafetyFilterConfig c;
  c.num_inputs = num_inputs;
  c.params = s.controller.params;
  c.u_min = u_min;
  c.u_max = u_max;
  c.dhdt = s.controller.dhdt;
  c.danger = s.controller.danger;
  c.inflation = s.controller.inflation;
  c.class_k = s.controller.class_k;
  c.rotation = s.controller.rotation;
  c.relaxation_weight = s.controller.relaxation_weight;
  c.relaxation = s.controller.relaxation;
  c.cull_far_pairs = s.controller.cull_far_pairs;
  c.escape = s.controller.escape;
  return c;
}

PoseEkfSettings EkfSettings(const Scenario& s, bool planar) {
  PoseEkfSettings k;
  const double sp = std::max(s.sensor.noise_std, 1e-4), sr = std::max(s.sensor.rotation_noise_std, 1e-4);
  const double q = s.estimator.process_noise, qw = s.estimator.angular_process_noise;
  if (planar) {
    constexpr double kExact = 1e-4 * 1e-4;  // variance of an exactly measured (out-of-plane) component
    k.position_measurement_covariance = Eigen::Vector3d(sp * sp, sp * sp, kExact).asDiagonal();
    k.rotation_measurement_covariance = Eigen::Vector3d(kExact, kExact, sr * sr).asDiagonal();
    k.acceleration_noise_density = Eigen::Vector3d(q, q, 1e-6 * q).asDiagonal();
    k.angular_acceleration_noise_density = Eigen::Vector3d(1e-6 * qw, 1e-6 * qw, qw).asDiagonal();
  } else {
    k.position_measurement_covariance = sp * sp * Eigen::Matrix3d::Identity();
    k.rotation_measurement_covariance = sr * sr * Eigen::Matrix3d::Identity();
    k.acceleration_noise_density = q * Eigen::Matrix3d::Identity();
    k.angular_acceleration_noise_density = qw * Eigen::Matrix3d::Identity();
  }
  k.initial_velocity_std = s.estimator.initial_velocity_std;
  k.initial_angular_velocity_std = s.estimator.initial_angular_velocity_std;
  if (s.estimator.gate_chi2 > 0) k.gate_chi2 = s.estimator.gate_chi2;
  return k;
}

Eigen::Vector4d NoisyQuaternion(const Eigen::Matrix3d& R_WO, const Eigen::Vector3d& dtheta) {
  const Eigen::Quaterniond qz(ExpSO3(dtheta) * R_WO);
  return Eigen::Vector4d(qz.w(), qz.x(), qz.y(), qz.z());
}

bool FillFromPoseEkf(const PoseEkf& ekf, double t, double dt, bool orientation, ObstacleState* o) {
  PoseMeanPrediction e;
  if (!ekf.PredictMeanAt(t, e)) return false;
  o->X_WO = e.pose();
  o->v_WO = e.velocity;
  o->w_WO = e.angular_velocity;
  o->Sigma_p = e.position_covariance;
  o->Sigma_theta.setZero();
  o->Sigma_ptheta.setZero();
  if (orientation) {
    const std::optional<PoseEstimate> full = ekf.PredictAt(t);
    if (full) {
      o->Sigma_theta = full->covariance.block<3, 3>(6, 6);
      o->Sigma_ptheta = full->covariance.block<3, 3>(0, 6);
    }
  }
  o->X_WO_next = Pose(o->X_WO.translation() + dt * o->v_WO, ExpSO3(dt * o->w_WO) * o->X_WO.rotation());
  return true;
}

StepTimes SummarizeStepTimes(const std::vector<double>& us) {
  StepTimes t;
  if (us.empty()) return t;
  std::vector<double> sorted = us;  // sorted once for both quantiles
  std::sort(sorted.begin(), sorted.end());
  t.median = QuantileOfSorted(sorted, 0.5);
  t.p99 = QuantileOfSorted(sorted, 0.99);
  t.max = sorted.back();
  return t;
}

TruthMonitor::TruthMonitor(const Scenario& s, const std::vector<Shape>& robot_shapes)
    : s_(&s),
      robot_shapes_(&robot_shapes),
      X_OP_(s.obstacles.size()),
      truth_(s.obstacles.size()),
      min_h_prim_(robot_shapes.size(), std::numeric_limits<double>::infinity()),
      min_d_obs_(s.obstacles.size(), std::numeric_limits<double>::infinity()),
      beta_(s.controller.params.beta) {
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    X_OP_[j] = s.obstacles[j].X_OP;
    X_OP_[j].resize(s.obstacles[j].shapes.size());
  }
  for (size_t i = 0; i < robot_shapes.size(); ++i) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      for (size_t l = 0; l < s.obstacles[j].shapes.size(); ++l) {
        const ObstacleSpec& o = s.obstacles[j];
        const bool mesh = l < o.meshes.size() && o.meshes[l] != nullptr;
        Pair pr{static_cast<int>(i), static_cast<int>(j), static_cast<int>(l), MakeFclShape(robot_shapes[i]),
                mesh ? MakeFclMesh(*o.meshes[l]) : MakeFclShape(o.shapes[l]), std::nullopt};
        if (mesh) pr.hull = MakeFclShape(o.shapes[l]);
        has_meshes_ = has_meshes_ || mesh;
        pairs_.push_back(std::move(pr));
      }
    }
  }
  h_true_.resize(pairs_.size());
  dist_.resize(pairs_.size());
}

double TruthMonitor::Check(double t, const std::vector<Pose>& X_WR, bool full) {
  const Scenario& s = *s_;
  for (size_t j = 0; j < s.obstacles.size(); ++j) truth_[j] = Evaluate(s.obstacles[j].motion, t);
  double md = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const Pair& pr = pairs_[k];
    const Pose& X_WA = X_WR[pr.robot];
    const Pose X_WB = truth_[pr.obstacle].X_WO * X_OP_[pr.obstacle][pr.primitive];
    const double d = FclSignedDistance(pr.fa, X_WA, pr.fb, X_WB);
    md = std::min(md, d);
    if (pr.hull && full) max_hull_gap_ = std::max(max_hull_gap_, d - FclSignedDistance(pr.fa, X_WA, *pr.hull, X_WB));
    min_d_obs_[pr.obstacle] = std::min(min_d_obs_[pr.obstacle], d);
    if (full) {
      dist_[k] = d;
      const ScalingResult r = ComputeScaling((*robot_shapes_)[pr.robot], X_WA, s.obstacles[pr.obstacle].shapes[pr.primitive],
                                             X_WB, ScalingSettings{});
      h_true_[k] = r.ok() ? r.alpha - beta_ : std::numeric_limits<double>::quiet_NaN();
      min_h_prim_[pr.robot] = std::min(min_h_prim_[pr.robot], h_true_[k]);
    }
  }
  return md;
}

void RunLoop(const Scenario& s, RobotHarness& harness, const RunOptions& options, RunResult* result) {
  RunLog& log = result->log;
  RunSummary& sum = result->summary;
  sum.scenario = s.name;
  sum.controller = ControllerName(s.controller);
  sum.seed = s.seed;
  TruthMonitor truth(s, harness.robot_shapes());
  const std::vector<std::string> pair_names = PairNames(s);

  // Columns.
  auto& cols = log.columns;
  cols = harness.LeadingColumns();
  const char* pose_fields[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    const std::string o = "obs" + std::to_string(j) + "_";
    for (const char* f : pose_fields) cols.push_back(o + f);
    for (const char* f : pose_fields) cols.push_back(o + "est_" + f);
    for (const char* f : {"vx", "vy", "vz"}) cols.push_back(o + "est_" + f);
    for (const char* f : {"x", "y", "z"}) cols.push_back(o + "meas_" + f);
    cols.push_back(o + "est_std");
    cols.push_back(o + "meas_age");
  }
  for (const auto& n : harness.ValueNames()) cols.push_back("h_ctrl_" + n);
  for (const auto& n : pair_names) cols.push_back("h_true_" + n);
  for (const auto& n : pair_names) cols.push_back("dist_" + n);
  cols.push_back("step_us");
  cols.push_back("max_slack");

  const int ticks = static_cast<int>(std::floor(s.duration / s.dt + 1e-9)) + 1;
  log.data.reserve(static_cast<size_t>(ticks) * cols.size());
  log.qp_status.reserve(ticks);
  log.status.reserve(ticks);
  std::vector<double> step_us;
  step_us.reserve(ticks);
  sum.min_distance = std::numeric_limits<double>::infinity();
  sum.min_h_true = std::numeric_limits<double>::infinity();
  const bool estimated = s.estimator.type != EstimatorType::kTruth;
  const double ahead = s.estimator.predict_steps * s.dt;
  EstimateQuality quality(s.controller.params.k);
  int unsafe_ticks = 0;
  bool h_true_nan = false;
  auto distance = [&](double t, double md) {
    sum.min_distance = std::min(sum.min_distance, md);
    if (md <= 0 && !sum.collided) {
      sum.collided = true;
      sum.first_collision_time = t;
    }
  };
  const double h = s.dt / s.plant_substeps;

  for (int i = 0; i < ticks; ++i) {
    const double t = i * s.dt;
    distance(t, truth.Check(t, harness.RobotPoses(), true));
    bool unsafe = false;
    for (double v : truth.h_true()) {
      if (v < sum.min_h_true) {
        sum.min_h_true = v;
        sum.min_h_true_time = t;
      }
      if (!(v >= 0)) unsafe = true;
      if (std::isnan(v)) h_true_nan = true;
    }
    unsafe_ticks += unsafe;
    harness.Sense(t, truth.truth(), result, options);
    const auto t0 = std::chrono::steady_clock::now();
    harness.Control();
    const auto t1 = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    step_us.push_back(us);
    const TickStatus st = harness.AfterControl(t);
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      if (!estimated || !harness.has_estimate(j)) continue;
      const ObstacleState& o = harness.estimate(j);
      quality.Add(o.X_WO.translation(), o.Sigma_p, Evaluate(s.obstacles[j].motion, t + ahead).X_WO.translation());
    }
    // Log.
    auto& d = log.data;
    harness.AppendLeading(t, &d);
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      const ObstacleState& e = harness.estimate(j);
      for (const Pose* X : {&truth.truth()[j].X_WO, &e.X_WO}) {
        const Eigen::Quaterniond q(X->rotation());
        d.insert(d.end(), {X->translation().x(), X->translation().y(), X->translation().z(), q.w(), q.x(), q.y(), q.z()});
      }
      const Eigen::Vector3d& m = harness.last_measurement(j);
      d.insert(d.end(), {e.v_WO.x(), e.v_WO.y(), e.v_WO.z(), m.x(), m.y(), m.z()});
      d.push_back(estimated && harness.has_estimate(j) ? LargestStd(e.Sigma_p) : 0.0);
      d.push_back(harness.last_accepted(j) >= 0 ? t - harness.last_accepted(j) : -1.0);
    }
    harness.AppendValues(&d);
    d.insert(d.end(), truth.h_true().begin(), truth.h_true().end());
    d.insert(d.end(), truth.dist().begin(), truth.dist().end());
    d.push_back(us);
    d.push_back(st.max_slack);
    log.qp_status.emplace_back(st.qp_status);
    log.status.emplace_back(st.status);
    ++sum.qp_status_counts[std::string(st.qp_status)];
    ++sum.status_counts[std::string(st.status)];
    sum.max_slack = std::max(sum.max_slack, st.max_slack);
    sum.escaped_ticks += st.escaped;
    harness.UpdateSummary(t, &sum);
    if (i + 1 == ticks) break;
    // Plant, with the collision check (and the harness's between-tick work) at every substep.
    harness.StartPeriod(t);
    for (int k = 1; k <= s.plant_substeps; ++k) {
      harness.Substep(t + k * h, h);
      if (k < s.plant_substeps) {
        distance(t + k * h, truth.Check(t + k * h, harness.RobotPoses(), false));
        harness.BetweenTicks(t + k * h);
      }
    }
  }
  sum.ticks = ticks;
  sum.unsafe_tick_fraction = static_cast<double>(unsafe_ticks) / ticks;
  if (estimated) sum.measurement_counts = harness.Counts().ToMap();
  sum.max_position_error = quality.max_error();
  sum.mahalanobis_coverage = quality.coverage();
  sum.step_time_us = SummarizeStepTimes(step_us);
  harness.Finish(truth, &sum);
  if (truth.has_meshes()) sum.max_hull_gap = truth.max_hull_gap();
  if (h_true_nan) sum.min_h_true = std::nan("");  // a failed solve at the true poses: not known to be safe
  if (truth.num_pairs() == 0) sum.min_distance = sum.min_h_true = 0;
}

}  // namespace internal
}  // namespace tvcbf::sim
