#include "tvcbf/sim/planar_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>

#include "tvcbf/barrier/states.h"
#include "tvcbf/baselines/circular_cbf.h"
#include "tvcbf/baselines/mpc.h"
#include "tvcbf/collision/scaling.h"
#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/estimation/pose_ekf.h"
#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/sim/run_loop.h"
#include "tvcbf/sim/sensor_faults.h"
#include "tvcbf/common/check.h"

namespace tvcbf::sim {
namespace {

// ------------------------------------------------------------------ controllers

Eigen::VectorXd ToX(const Eigen::Vector2d& v) { return Eigen::VectorXd(v); }

CbfQpSettings QpSettingsFor(const Scenario& s) {
  CbfQpSettings q;
  q.u_min = ToX(s.robot.u_min);
  q.u_max = ToX(s.robot.u_max);
  q.relaxation_weight = s.controller.relaxation_weight;
  q.relaxation = s.controller.relaxation;
  return q;
}

class TvcbfController final : public Controller {
 public:
  explicit TvcbfController(const Scenario& s)
      : filter_(internal::FilterConfigFor(s, 2, ToX(s.robot.u_min), ToX(s.robot.u_max)), s.robot.shapes,
                internal::ObstacleModels(s)),
        offsets_(Offsets(s)) {
    PlanarRobotStates(offsets_, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), robot_);  // sizes robot_ once
    names_ = PairNames(s);
  }

  void Step(const ControllerInput& in, ControllerOutput* out) override {
    PlanarRobotStates(offsets_, in.p_robot, in.v_robot, robot_);
    const FilterOutput& f = filter_.Step(robot_, in.obstacles, in.u_ref);
    out->u = f.u.head<2>();
    out->status = FilterStatusName(f.status);
    out->qp_status = QpStatusName(f.qp_status);
    out->max_slack = f.max_slack;
    out->escaped = f.escaped;
    for (int k = 0; k < f.num_pairs; ++k) out->values[k] = f.pairs[k].h;
  }

 private:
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
      obs_[j].p = in.obstacles[j].X_WO.translation();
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
  ObstacleTracker(const Scenario& s, double dt)
      : spec_(s.estimator), frame_(s.sensor.frame), dt_(dt), orientation_(IsPoseDangerMode(s.controller.danger)) {
    if (spec_.type == EstimatorType::kPoseEkf) ekf_.emplace(internal::EkfSettings(s, true));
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

  // z: the position measured at t in the sensor's frame; z_q the measured
  // orientation [w, x, y, z] (used by pose_ekf only).
  MeasurementStatus Measure(double t, const Eigen::Vector3d& z, const Eigen::Vector4d& z_q) {
    if (ekf_) {
      const MeasurementStatus st = ekf_->Update(t, z, z_q);  // initialises an uninitialised filter
      if (st == MeasurementStatus::kAccepted) last_accepted_ = t;
      return st;
    }
    if (!kf_) return MeasurementStatus::kAccepted;
    const MeasurementStatus st = kf_->Update(t, z);  // initialises an uninitialised filter
    if (st == MeasurementStatus::kAccepted) last_accepted_ = t;
    return st;
  }
  bool has_covariance() const {
    return (kf_.has_value() && kf_->initialized()) || (ekf_.has_value() && ekf_->initialized());
  }
  double last_accepted() const { return last_accepted_; }

  // The estimate handed to the controller at time t.
  ObstacleState Estimate(double t, const MotionState& truth, const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r) const {
    ObstacleState o;
    const double ahead = spec_.predict_steps * dt_;
    o.fd_dt = dt_;
    if (!kf_ && !ekf_) {
      o.X_WO = Pose(truth.X_WO.translation() + ahead * truth.v_WO, ExpSO3(ahead * truth.w_WO) * truth.X_WO.rotation());
      o.v_WO = truth.v_WO;
      o.w_WO = truth.w_WO;
      o.X_WO_next = Pose(o.X_WO.translation() + dt_ * o.v_WO, ExpSO3(dt_ * o.w_WO) * o.X_WO.rotation());
      return o;
    }
    if (ekf_ && ekf_->initialized()) {
      // The estimated pose (position and orientation) with its covariance.
      if (internal::FillFromPoseEkf(*ekf_, t + ahead, dt_, orientation_, &o)) {
        if (frame_ == SensorFrame::kRobot) {
          // The EKF tracks the pose relative to the (non-rotating) robot.
          o.X_WO.translation() += p_r + ahead * v_r;
          o.v_WO += v_r;
          o.X_WO_next = Pose(o.X_WO.translation() + dt_ * o.v_WO, ExpSO3(dt_ * o.w_WO) * o.X_WO.rotation());
        }
        return o;
      }
    }
    if (ekf_ || !kf_->initialized()) {
      // No measurement yet (a dropout or delay at the start): an estimate far
      // away with no motion, so the barrier is inactive (as in the arm loop).
      o.X_WO = Pose(Eigen::Vector3d(1e3, 1e3, 0), truth.X_WO.rotation());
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
    o.X_WO = Pose(p, ExpSO3(ahead * truth.w_WO) * truth.X_WO.rotation());
    o.v_WO = v;
    o.w_WO = truth.w_WO;
    o.Sigma_p = e.position_covariance();
    o.X_WO_next = Pose(p + dt_ * v, ExpSO3(dt_ * o.w_WO) * o.X_WO.rotation());
    return o;
  }

 private:
  EstimatorSpec spec_;
  SensorFrame frame_;
  double dt_;
  bool orientation_;  // the controller uses the orientation covariance (pose danger modes)
  std::optional<CvKalmanFilter> kf_;
  std::optional<PoseEkf> ekf_;
  double last_accepted_ = -1;
};

}  // namespace

std::unique_ptr<Controller> MakeController(const Scenario& s) {
  switch (s.controller.type) {
    case ControllerType::kTvcbf: return std::make_unique<TvcbfController>(s);
    case ControllerType::kCircularCbf: return std::make_unique<CircularController>(s);
    case ControllerType::kMpc: return std::make_unique<MpcController>(s);
    case ControllerType::kNone: return std::make_unique<NoController>(s);
  }
  ThrowInputError("controller.type", "is unknown");
}

namespace {

// The planar robot's half of the run loop (run_loop.h).
class PlanarHarness final : public internal::RobotHarness {
 public:
  explicit PlanarHarness(const Scenario& s)
      : s_(s),
        controller_(MakeController(s)),
        rng_(s.seed),
        offsets_(s.robot.offsets),
        meas_(s.obstacles.size(), Eigen::Vector3d::Constant(std::nan(""))),
        faults_(s.sensor, s.dt, s.seed),
        estimated_(s.estimator.type != EstimatorType::kTruth),
        has_goal_(s.reference.type == ReferenceType::kGoal),
        p_(s.robot.start) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) trackers_.emplace_back(s, s.dt);
    offsets_.resize(s.robot.shapes.size(), Eigen::Vector3d::Zero());
    X_WR_.resize(s.robot.shapes.size());
    in_.obstacles.resize(s.obstacles.size());
    in_.goal = s.reference.goal;
    in_.u_ref = Eigen::VectorXd::Zero(2);
    out_.values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(controller_->value_names().size()));
  }

  const std::vector<Shape>& robot_shapes() const override { return s_.robot.shapes; }
  std::vector<std::string> LeadingColumns() const override {
    return {"t", "robot_x", "robot_y", "robot_z", "uref_x", "uref_y", "u_x", "u_y"};
  }
  std::vector<std::string> ValueNames() const override { return controller_->value_names(); }
  const std::vector<Pose>& RobotPoses() override {
    for (size_t i = 0; i < X_WR_.size(); ++i) X_WR_[i] = Pose(p_ + offsets_[i], Eigen::Matrix3d::Identity());
    return X_WR_;
  }

  void Sense(double t, const std::vector<MotionState>& truth, RunResult* result, const RunOptions& options) override {
    const Scenario& s = s_;
    const bool robot_frame = s.sensor.frame == SensorFrame::kRobot;
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      const Eigen::Vector3d noise(s.sensor.noise_std * normal_(rng_), s.sensor.noise_std * normal_(rng_), 0);
      const Eigen::Vector3d p_o = truth[j].X_WO.translation();
      const Eigen::Vector3d z = robot_frame ? Eigen::Vector3d(p_o - p_ + noise) : Eigen::Vector3d(p_o + noise);
      // pose_ekf: the orientation measured with noise about z only (a planar
      // world; drawn after the position noise, and only for pose_ekf, so the
      // other estimators' noise streams are unchanged).
      Eigen::Vector4d z_q(1, 0, 0, 0);
      if (pose_ekf_) {
        const double dth_z = s.sensor.rotation_noise_std * normal_(rng_);
        z_q = internal::NoisyQuaternion(truth[j].X_WO.rotation(), Eigen::Vector3d(0, 0, dth_z));
      }
      const Eigen::Vector3d outlier = faults_.Outlier(true);
      if (!estimated_) {
        meas_[j] = robot_frame ? Eigen::Vector3d(z + p_) : z;
        continue;
      }
      if (!faults_.Admit(t, outlier, &counts_)) continue;
      const Eigen::Vector3d zf = z + outlier;
      in_flight_.Push(faults_.DeliveryTime(t), InFlight{j, t, zf, robot_frame ? Eigen::Vector3d(zf + p_) : zf, z_q});
    }
    in_flight_.PopDue(t, [&](const InFlight& m) {
      counts_.Count(trackers_[m.obstacle].Measure(m.t, m.z, m.z_q));
      meas_[m.obstacle] = m.z_world;
    });
    for (size_t j = 0; j < s.obstacles.size(); ++j) in_.obstacles[j] = trackers_[j].Estimate(t, truth[j], p_, v_);
    // Reference.
    if (has_goal_) {
      in_.u_ref = (s.reference.kp * (s.reference.goal - p_)).head<2>();
    } else {
      in_.u_ref = s.reference.u;
    }
    in_.p_robot = p_;
    in_.v_robot = v_;
    if (options.record_inputs) result->inputs.push_back(in_);
  }
  void Control() override { controller_->Step(in_, &out_); }
  internal::TickStatus AfterControl(double) override {
    u_ = out_.u;
    if (!u_.allFinite()) u_.setZero();  // never integrate a non-finite command
    return {out_.status, out_.qp_status, out_.max_slack, out_.escaped};
  }

  const ObstacleState& estimate(size_t j) const override { return in_.obstacles[j]; }
  bool has_estimate(size_t j) const override { return trackers_[j].has_covariance(); }
  double last_accepted(size_t j) const override { return trackers_[j].last_accepted(); }
  const Eigen::Vector3d& last_measurement(size_t j) const override { return meas_[j]; }

  void AppendLeading(double t, std::vector<double>* d) const override {
    // The controller's command as it came out (the plant gets zero if it is not finite).
    d->insert(d->end(), {t, p_.x(), p_.y(), p_.z(), in_.u_ref[0], in_.u_ref[1], out_.u.x(), out_.u.y()});
  }
  void AppendValues(std::vector<double>* d) const override {
    for (Eigen::Index k = 0; k < out_.values.size(); ++k) d->push_back(out_.values[k]);
  }
  void UpdateSummary(double t, RunSummary* sum) override {
    sum->max_abs_y = std::max(sum->max_abs_y, std::abs(p_.y() - s_.robot.start.y()));
    if (has_goal_ && !sum->goal_reached && (p_ - s_.reference.goal).norm() <= s_.reference.goal_tolerance) {
      sum->goal_reached = true;
      sum->time_to_goal = t;
    }
  }
  // Exact integration of p_dot = [u; 0] over the period.
  void StartPeriod(double) override { v_ = Eigen::Vector3d(u_.x(), u_.y(), 0); }
  void Substep(double, double h) override { p_ += h * v_; }
  internal::MeasurementCounts Counts() const override { return counts_; }
  void Finish(const internal::TruthMonitor&, RunSummary* sum) override { sum->final_position = p_; }

 private:
  struct InFlight {
    size_t obstacle;
    double t;
    Eigen::Vector3d z, z_world;
    Eigen::Vector4d z_q;  // [w, x, y, z]; pose_ekf only
  };
  const Scenario& s_;
  std::unique_ptr<Controller> controller_;
  std::vector<ObstacleTracker> trackers_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<Eigen::Vector3d> offsets_;
  std::vector<Pose> X_WR_;
  std::vector<Eigen::Vector3d> meas_;
  internal::SensorFaults faults_;
  internal::MeasurementCounts counts_;
  internal::DelayLine<InFlight> in_flight_;
  bool estimated_, has_goal_;
  bool pose_ekf_ = s_.estimator.type == EstimatorType::kPoseEkf;
  Eigen::Vector3d p_, v_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d u_ = Eigen::Vector2d::Zero();
  ControllerInput in_;
  ControllerOutput out_;
};

}  // namespace

RunResult RunPlanarScenario(const Scenario& s, const RunOptions& options) {
  RunResult result;
  PlanarHarness harness(s);
  internal::RunLoop(s, harness, options, &result);
  return result;
}

}  // namespace tvcbf::sim
