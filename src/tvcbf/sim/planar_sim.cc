#include "tvcbf/sim/planar_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>

#include "tvcbf/baselines/circular_cbf.h"
#include "tvcbf/baselines/mpc.h"
#include "tvcbf/collision/scaling.h"
#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/sim/arm_sim.h"
#include "tvcbf/sim/fcl_geometry.h"
#include "tvcbf/sim/run_util.h"
#include "tvcbf/sim/sensor_faults.h"

namespace tvcbf::sim {
namespace {

// ------------------------------------------------------------------ controllers

Eigen::VectorXd ToX(const Eigen::Vector2d& v) { return Eigen::VectorXd(v); }

CbfQpSettings QpSettingsFor(const Scenario& s) {
  CbfQpSettings q;
  q.u_min = ToX(s.robot.u_min);
  q.u_max = ToX(s.robot.u_max);
  q.relaxation_weight = s.controller.relaxation_weight;
  return q;
}

class TvcbfController final : public Controller {
 public:
  explicit TvcbfController(const Scenario& s) : filter_(Config(s), s.robot.shapes, internal::ObstacleModels(s)), offsets_(Offsets(s)) {
    robot_.resize(s.robot.shapes.size());
    for (auto& r : robot_) {
      r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
      r.J(0, 0) = 1;
      r.J(1, 1) = 1;
    }
    names_ = PairNames(s);
  }

  void Step(const ControllerInput& in, ControllerOutput* out) override {
    for (size_t i = 0; i < robot_.size(); ++i) {
      robot_[i].state.X_WR = Pose(in.p_robot + offsets_[i], Eigen::Matrix3d::Identity());
      robot_[i].state.v_WR = in.v_robot;
    }
    const FilterOutput& f = filter_.Step(robot_, in.obstacles, in.u_ref);
    out->u = f.u.head<2>();
    out->status = FilterStatusName(f.status);
    out->qp_status = QpStatusName(f.qp_status);
    out->max_slack = f.max_slack;
    for (int k = 0; k < f.num_pairs; ++k) out->values[k] = f.pairs[k].h;
  }

 private:
  static SafetyFilterConfig Config(const Scenario& s) {
    SafetyFilterConfig c;
    c.num_inputs = 2;
    c.params = s.controller.params;
    c.u_min = ToX(s.robot.u_min);
    c.u_max = ToX(s.robot.u_max);
    c.dhdt = s.controller.dhdt;
    c.danger = s.controller.danger;
    c.inflation = s.controller.inflation;
    c.relaxation_weight = s.controller.relaxation_weight;
    return c;
  }
  static std::vector<Eigen::Vector3d> Offsets(const Scenario& s) {
    std::vector<Eigen::Vector3d> o = s.robot.offsets;
    o.resize(s.robot.shapes.size(), Eigen::Vector3d::Zero());
    return o;
  }

  SafetyFilter filter_;
  std::vector<Eigen::Vector3d> offsets_;
  std::vector<RobotPrimitiveState> robot_;
};

class CircularController final : public Controller {
 public:
  explicit CircularController(const Scenario& s)
      : cbf_(QpSettingsFor(s), s.robot.shapes[0].bounding_radius(), s.controller.params.gamma, Sets(s)) {
    for (size_t j = 0; j < s.controller.circles.size(); ++j) {
      for (size_t c = 0; c < s.controller.circles[j].centres.size(); ++c) {
        names_.push_back("r0_o" + std::to_string(j) + "_c" + std::to_string(c));
      }
    }
  }
  void Step(const ControllerInput& in, ControllerOutput* out) override {
    const FilterStatus st = cbf_.Step(in.p_robot, in.obstacles, in.u_ref);
    out->u = cbf_.u().head<2>();
    out->status = FilterStatusName(st);
    out->qp_status = QpStatusName(cbf_.qp().qp_status());
    out->max_slack = cbf_.qp().max_slack();
    out->values = cbf_.h();
  }

 private:
  static std::vector<baselines::CircleSet> Sets(const Scenario& s) {
    std::vector<baselines::CircleSet> v;
    for (const CircleCover& c : s.controller.circles) v.push_back({c.radius, c.centres});
    return v;
  }
  baselines::CircularCbf cbf_;
};

class MpcController final : public Controller {
 public:
  explicit MpcController(const Scenario& s)
      : mpc_(s.controller.mpc, s.robot.shapes[0].bounding_radius(), static_cast<int>(s.obstacles.size()),
             s.robot.u_min, s.robot.u_max),
        obs_(s.obstacles.size()) {
    names_ = {"min_signed_distance"};
  }
  void Step(const ControllerInput& in, ControllerOutput* out) override {
    for (size_t j = 0; j < obs_.size(); ++j) {
      obs_[j].p = in.obstacles[j].X_WO.p_WB;
      obs_[j].v = in.obstacles[j].v_WO;
    }
    const baselines::MpcOutput& o = mpc_.Step(in.p_robot, in.goal, obs_);
    out->u = o.u;
    out->status = baselines::MpcStatusName(o.status);
    out->qp_status = QpStatusName(o.qp_status);
    out->max_slack = o.max_slack;
    out->values[0] = o.min_signed_distance;
  }

 private:
  baselines::PlanarMpc mpc_;
  std::vector<baselines::MpcObstacle> obs_;
};

class NoController final : public Controller {
 public:
  explicit NoController(const Scenario& s) : lo_(s.robot.u_min), hi_(s.robot.u_max) {}
  void Step(const ControllerInput& in, ControllerOutput* out) override {
    out->u = in.u_ref.head<2>().cwiseMax(lo_).cwiseMin(hi_);
    out->status = "ok";
    out->qp_status = "none";
  }

 private:
  Eigen::Vector2d lo_, hi_;
};

// ------------------------------------------------------------------ estimation

// One obstacle's sensor + estimator. In the robot frame the filter tracks the
// relative position r = p_o - p_r; the estimate is mapped back to the world
// with the robot's known position and velocity.
class ObstacleTracker {
 public:
  ObstacleTracker(const Scenario& s, double dt) : spec_(s.estimator), frame_(s.sensor.frame), dt_(dt) {
    if (spec_.type == EstimatorType::kKalman) {
      CvKalmanSettings k;
      const double sigma = std::max(s.sensor.noise_std, 1e-3);  // a noiseless sensor still needs R > 0
      k.measurement_covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, 1e-6).asDiagonal();
      const double q = spec_.process_noise;
      k.process_noise_density = Eigen::Vector3d(q, q, 1e-6 * std::max(q, 1e-12)).asDiagonal();
      k.initial_velocity_std = spec_.initial_velocity_std;
      if (spec_.gate_chi2 > 0) k.gate_chi2 = spec_.gate_chi2;
      kf_.emplace(k);
    }
  }

  // z: the position measured at t in the sensor's frame.
  MeasurementStatus Measure(double t, const Eigen::Vector3d& z) {
    if (!kf_) return MeasurementStatus::kAccepted;
    const MeasurementStatus st = kf_->Update(t, z);  // initialises an uninitialised filter
    if (st == MeasurementStatus::kAccepted) last_accepted_ = t;
    return st;
  }
  bool has_estimate() const { return !kf_ || kf_->initialized(); }
  bool has_covariance() const { return kf_.has_value() && kf_->initialized(); }
  double last_accepted() const { return last_accepted_; }

  // The estimate handed to the controller at time t.
  ObstacleState Estimate(double t, const MotionState& truth, const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r) const {
    ObstacleState o;
    const double ahead = spec_.predict_steps * dt_;
    o.fd_dt = dt_;
    if (!kf_) {
      o.X_WO = Pose(truth.X_WO.p_WB + ahead * truth.v_WO, ExpSO3(ahead * truth.w_WO) * truth.X_WO.R_WB);
      o.v_WO = truth.v_WO;
      o.w_WO = truth.w_WO;
      o.X_WO_next = Pose(o.X_WO.p_WB + dt_ * o.v_WO, ExpSO3(dt_ * o.w_WO) * o.X_WO.R_WB);
      return o;
    }
    if (!kf_->initialized()) {
      // No measurement yet (a dropout or delay at the start): an estimate far
      // away with no motion, so the barrier is inactive (as in the arm loop).
      o.X_WO = Pose(Eigen::Vector3d(1e3, 1e3, 0), truth.X_WO.R_WB);
      o.v_WO.setZero();
      o.w_WO.setZero();
      o.Sigma_p.setZero();
      o.X_WO_next = o.X_WO;
      return o;
    }
    const auto pred = kf_->PredictAt(t + ahead);
    const CvKalmanEstimate& e = pred ? *pred : kf_->estimate();
    Eigen::Vector3d p = e.position(), v = e.velocity();
    if (frame_ == SensorFrame::kRobot) {
      // r(t + ahead) = p_o - p_r(t + ahead), with the robot holding its velocity.
      p += p_r + ahead * v_r;
      v += v_r;
    }
    // Orientation is not estimated in the planar harness: the true one (see docs/scenarios.md).
    o.X_WO = Pose(p, ExpSO3(ahead * truth.w_WO) * truth.X_WO.R_WB);
    o.v_WO = v;
    o.w_WO = truth.w_WO;
    o.Sigma_p = e.position_covariance();
    o.X_WO_next = Pose(p + dt_ * v, ExpSO3(dt_ * o.w_WO) * o.X_WO.R_WB);
    return o;
  }

 private:
  EstimatorSpec spec_;
  SensorFrame frame_;
  double dt_;
  std::optional<CvKalmanFilter> kf_;
  double last_accepted_ = -1;
};

// ------------------------------------------------------------------ ground truth

struct TruthPair {
  int robot = 0, obstacle = 0, primitive = 0;
  FclShape fa, fb;
};

using internal::PrimitivePose;

}  // namespace

std::unique_ptr<Controller> MakeController(const Scenario& s) {
  switch (s.controller.type) {
    case ControllerType::kTvcbf: return std::make_unique<TvcbfController>(s);
    case ControllerType::kCircularCbf: return std::make_unique<CircularController>(s);
    case ControllerType::kMpc: return std::make_unique<MpcController>(s);
    case ControllerType::kNone: return std::make_unique<NoController>(s);
  }
  throw std::invalid_argument("controller.type: unknown");
}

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

RunResult RunScenario(const Scenario& s, const RunOptions& options) {
  Validate(s);
  if (s.robot_type == RobotType::kArm) return RunArmScenario(s, options);
  RunResult result;
  RunLog& log = result.log;
  RunSummary& sum = result.summary;
  sum.scenario = s.name;
  sum.controller = ControllerName(s.controller);
  sum.seed = s.seed;

  std::unique_ptr<Controller> controller = MakeController(s);
  std::vector<ObstacleTracker> trackers;
  for (size_t j = 0; j < s.obstacles.size(); ++j) trackers.emplace_back(s, s.dt);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  std::vector<Eigen::Vector3d> offsets = s.robot.offsets;
  offsets.resize(s.robot.shapes.size(), Eigen::Vector3d::Zero());
  std::vector<std::vector<Pose>> X_OP(s.obstacles.size());
  std::vector<TruthPair> pairs;
  for (size_t i = 0; i < s.robot.shapes.size(); ++i) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      X_OP[j] = s.obstacles[j].X_OP;
      X_OP[j].resize(s.obstacles[j].shapes.size());
      for (size_t l = 0; l < s.obstacles[j].shapes.size(); ++l) {
        pairs.push_back({static_cast<int>(i), static_cast<int>(j), static_cast<int>(l),
                         MakeFclShape(s.robot.shapes[i]), MakeFclShape(s.obstacles[j].shapes[l])});
      }
    }
  }
  const std::vector<std::string> pair_names = PairNames(s);
  const std::vector<std::string>& value_names = controller->value_names();

  // Columns.
  auto& cols = log.columns;
  cols = {"t", "robot_x", "robot_y", "robot_z", "uref_x", "uref_y", "u_x", "u_y"};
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
  for (const auto& n : value_names) cols.push_back("h_ctrl_" + n);
  for (const auto& n : pair_names) cols.push_back("h_true_" + n);
  for (const auto& n : pair_names) cols.push_back("dist_" + n);
  cols.push_back("step_us");
  cols.push_back("max_slack");

  const int ticks = static_cast<int>(std::floor(s.duration / s.dt + 1e-9)) + 1;
  log.data.reserve(static_cast<size_t>(ticks) * cols.size());
  log.qp_status.reserve(ticks);
  log.status.reserve(ticks);

  Eigen::Vector3d p = s.robot.start, v = Eigen::Vector3d::Zero();
  const bool has_goal = s.reference.type == ReferenceType::kGoal;
  ControllerInput in;
  in.obstacles.resize(s.obstacles.size());
  std::vector<ObstacleState>& estimates = in.obstacles;
  std::vector<MotionState> truth(s.obstacles.size());
  std::vector<Eigen::Vector3d> meas(s.obstacles.size(), Eigen::Vector3d::Constant(std::nan("")));
  internal::SensorFaults faults(s.sensor, s.dt, s.seed);
  internal::MeasurementCounts counts;
  struct InFlight {
    size_t obstacle;
    double t;
    Eigen::Vector3d z, z_world;
  };
  internal::DelayLine<InFlight> in_flight;
  const bool estimated = s.estimator.type != EstimatorType::kTruth;
  const double ahead = s.estimator.predict_steps * s.dt;
  internal::EstimateQuality quality(s.controller.params.k);
  int unsafe_ticks = 0;
  bool h_true_nan = false;
  in.goal = s.reference.goal;
  in.u_ref = Eigen::VectorXd::Zero(2);
  ControllerOutput out;
  out.values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(value_names.size()));
  std::vector<double> step_us;
  step_us.reserve(ticks);
  std::vector<double> h_true(pairs.size()), dist(pairs.size());
  sum.min_distance = std::numeric_limits<double>::infinity();
  sum.min_h_true = std::numeric_limits<double>::infinity();
  ScalingSettings scaling;
  const double beta = s.controller.params.beta;

  auto truth_at = [&](double t, bool full, double* min_dist) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) truth[j] = Evaluate(s.obstacles[j].motion, t);
    double md = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < pairs.size(); ++k) {
      const TruthPair& tp = pairs[k];
      const Pose X_WA(p + offsets[tp.robot], Eigen::Matrix3d::Identity());
      const Pose X_WB = PrimitivePose(truth[tp.obstacle].X_WO, X_OP[tp.obstacle][tp.primitive]);
      const double d = FclSignedDistance(tp.fa, X_WA, tp.fb, X_WB);
      md = std::min(md, d);
      if (full) {
        dist[k] = d;
        const ScalingResult r = ComputeScaling(s.robot.shapes[tp.robot], X_WA,
                                               s.obstacles[tp.obstacle].shapes[tp.primitive], X_WB, scaling);
        h_true[k] = r.ok() ? r.alpha - beta : std::numeric_limits<double>::quiet_NaN();
      }
    }
    *min_dist = md;
  };

  for (int i = 0; i < ticks; ++i) {
    const double t = i * s.dt;
    double md = 0;
    truth_at(t, true, &md);
    sum.min_distance = std::min(sum.min_distance, md);
    bool unsafe = false;
    for (double h : h_true) {
      if (h < sum.min_h_true) {
        sum.min_h_true = h;
        sum.min_h_true_time = t;
      }
      if (!(h >= 0)) unsafe = true;
      if (std::isnan(h)) h_true_nan = true;
    }
    unsafe_ticks += unsafe;
    if (md <= 0 && !sum.collided) {
      sum.collided = true;
      sum.first_collision_time = t;
    }
    // Sense and estimate.
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      const Eigen::Vector3d noise(s.sensor.noise_std * normal(rng), s.sensor.noise_std * normal(rng), 0);
      const Eigen::Vector3d p_o = truth[j].X_WO.p_WB;
      const Eigen::Vector3d z = s.sensor.frame == SensorFrame::kRobot ? Eigen::Vector3d(p_o - p + noise)
                                                                      : Eigen::Vector3d(p_o + noise);
      const Eigen::Vector3d outlier = faults.Outlier(true);
      if (!estimated) {
        meas[j] = s.sensor.frame == SensorFrame::kRobot ? Eigen::Vector3d(z + p) : z;
        continue;
      }
      ++counts.taken;
      if (faults.Dropped(t)) {
        ++counts.dropped;
        continue;
      }
      if (faults.any_outliers() && outlier.squaredNorm() > 0) ++counts.outliers;
      const Eigen::Vector3d zf = z + outlier;
      in_flight.Push(faults.DeliveryTime(t),
                     InFlight{j, t, zf, s.sensor.frame == SensorFrame::kRobot ? Eigen::Vector3d(zf + p) : zf});
    }
    in_flight.PopDue(t, [&](const InFlight& m) {
      counts.Count(trackers[m.obstacle].Measure(m.t, m.z));
      meas[m.obstacle] = m.z_world;
    });
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      estimates[j] = trackers[j].Estimate(t, truth[j], p, v);
      if (!estimated || !trackers[j].has_estimate()) continue;
      quality.Add(estimates[j].X_WO.p_WB, estimates[j].Sigma_p, Evaluate(s.obstacles[j].motion, t + ahead).X_WO.p_WB);
    }
    // Reference and command.
    if (has_goal) {
      in.u_ref = (s.reference.kp * (s.reference.goal - p)).head<2>();
    } else {
      in.u_ref = s.reference.u;
    }
    in.p_robot = p;
    in.v_robot = v;
    if (options.record_inputs) result.inputs.push_back(in);
    const auto t0 = std::chrono::steady_clock::now();
    controller->Step(in, &out);
    const auto t1 = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    step_us.push_back(us);
    Eigen::Vector2d u = out.u;
    if (!u.allFinite()) u.setZero();  // never integrate a non-finite command
    // Log.
    auto& d = log.data;
    // The controller's command as it came out (the plant gets zero if it is not finite).
    d.insert(d.end(), {t, p.x(), p.y(), p.z(), in.u_ref[0], in.u_ref[1], out.u.x(), out.u.y()});
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      for (const Pose* X : {&truth[j].X_WO, &estimates[j].X_WO}) {
        const Eigen::Quaterniond q(X->R_WB);
        d.insert(d.end(), {X->p_WB.x(), X->p_WB.y(), X->p_WB.z(), q.w(), q.x(), q.y(), q.z()});
      }
      d.insert(d.end(), {estimates[j].v_WO.x(), estimates[j].v_WO.y(), estimates[j].v_WO.z()});
      d.insert(d.end(), {meas[j].x(), meas[j].y(), meas[j].z()});
      d.push_back(trackers[j].has_covariance() ? internal::LargestStd(estimates[j].Sigma_p) : 0.0);
      d.push_back(trackers[j].last_accepted() >= 0 ? t - trackers[j].last_accepted() : -1.0);
    }
    for (Eigen::Index k = 0; k < out.values.size(); ++k) d.push_back(out.values[k]);
    d.insert(d.end(), h_true.begin(), h_true.end());
    d.insert(d.end(), dist.begin(), dist.end());
    d.push_back(us);
    d.push_back(out.max_slack);
    log.qp_status.emplace_back(out.qp_status);
    log.status.emplace_back(out.status);
    ++sum.qp_status_counts[std::string(out.qp_status)];
    ++sum.status_counts[std::string(out.status)];
    sum.max_slack = std::max(sum.max_slack, out.max_slack);
    sum.max_abs_y = std::max(sum.max_abs_y, std::abs(p.y() - s.robot.start.y()));
    if (has_goal && !sum.goal_reached && (p - s.reference.goal).norm() <= s.reference.goal_tolerance) {
      sum.goal_reached = true;
      sum.time_to_goal = t;
    }
    if (i + 1 == ticks) break;
    // Plant: exact integration over the period, checked at every substep.
    v = Eigen::Vector3d(u.x(), u.y(), 0);
    const double h = s.dt / s.plant_substeps;
    for (int k = 1; k <= s.plant_substeps; ++k) {
      p += h * v;
      if (k < s.plant_substeps) {
        double mds = 0;
        truth_at(t + k * h, false, &mds);
        sum.min_distance = std::min(sum.min_distance, mds);
        if (mds <= 0 && !sum.collided) {
          sum.collided = true;
          sum.first_collision_time = t + k * h;
        }
      }
    }
  }
  sum.ticks = ticks;
  sum.final_position = p;
  sum.unsafe_tick_fraction = static_cast<double>(unsafe_ticks) / ticks;
  if (estimated) sum.measurement_counts = counts.ToMap();
  sum.max_position_error = quality.max_error();
  sum.mahalanobis_coverage = quality.coverage();
  sum.step_time_us = internal::SummarizeStepTimes(step_us);
  if (h_true_nan) sum.min_h_true = std::nan("");  // a failed solve at the true poses: not known to be safe
  if (pairs.empty()) sum.min_distance = sum.min_h_true = 0;
  return result;
}

}  // namespace tvcbf::sim
