#include "tvcbf/sim/arm_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/fcl/fcl_geometry.h"
#include "tvcbf/sim/run_loop.h"
#include "tvcbf/common/check.h"

namespace tvcbf::sim {
namespace {

Pose Extrapolate(const Pose& X, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double dt) {
  return Pose(X.translation() + dt * v, ExpSO3(dt * w) * X.rotation());
}

class KinematicArmPlant final : public ArmPlant {
 public:
  explicit KinematicArmPlant(const Scenario& s)
      : q_(s.arm.q0),
        qdot_(Eigen::VectorXd::Zero(s.arm.q0.size())),
        lo_(s.arm.model->chain.PositionLowerLimits()),
        hi_(s.arm.model->chain.PositionUpperLimits()),
        amax_(s.arm.qddot_max),
        lag_(s.arm.lag) {}
  void Step(double h, const Eigen::VectorXd& u) override {
    for (Eigen::Index i = 0; i < q_.size(); ++i) {
      const double a = std::clamp((u[i] - qdot_[i]) / lag_, -amax_[i], amax_[i]);
      qdot_[i] += h * a;
      q_[i] += h * qdot_[i];
      if (q_[i] < lo_[i] || q_[i] > hi_[i]) {
        q_[i] = std::clamp(q_[i], lo_[i], hi_[i]);
        qdot_[i] = 0;
      }
    }
  }
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qdot() const override { return qdot_; }

 private:
  Eigen::VectorXd q_, qdot_, lo_, hi_, amax_;
  double lag_;
};

SafetyFilterConfig ArmFilterConfig(const Scenario& s) {
  SafetyFilterConfig c = internal::FilterConfigFor(s, s.arm.model->chain.nq(), -s.arm.qdot_max, s.arm.qdot_max);
  c.self_pairs = SelfCollisionPairs(s.arm);
  return c;
}

}  // namespace

std::vector<SelfCollisionPair> SelfCollisionPairs(const ArmSpec& arm) {
  std::vector<SelfCollisionPair> pairs;
  const Eigen::VectorXd& q = arm.self_collision_q.size() > 0 ? arm.self_collision_q : arm.qbar;
  if (!arm.self_collision || !arm.model || q.size() != arm.model->chain.nq()) return pairs;
  const RobotModel& m = *arm.model;
  RobotData data(m);
  ForwardKinematics(m, data, q);
  std::vector<FclShape> fcl;
  for (const Shape& shape : m.shapes) fcl.push_back(MakeFclShape(shape));
  auto link = [&](int i) -> const std::string& { return m.chain.frame(m.attachments[i].frame).name; };
  auto joints = [&](int i) { return m.chain.frame(m.attachments[i].frame).num_supporting; };
  for (int a = 0; a < m.num_primitives(); ++a) {
    for (int b = a + 1; b < m.num_primitives(); ++b) {
      if (std::abs(joints(a) - joints(b)) < 2) continue;  // same or adjacent bodies
      bool disabled = false;
      for (const auto& [l1, l2] : arm.self_collision_disabled) {
        disabled = disabled || (l1 == link(a) && l2 == link(b)) || (l1 == link(b) && l2 == link(a));
      }
      if (disabled) continue;
      if (FclSignedDistance(fcl[a], data.X_WP[a], fcl[b], data.X_WP[b]) < arm.self_collision_margin) continue;
      pairs.push_back({a, b});
    }
  }
  return pairs;
}

std::unique_ptr<ArmPlant> MakeKinematicArmPlant(const Scenario& s) {
  return std::make_unique<KinematicArmPlant>(WithDefaults(s));
}

// ------------------------------------------------------------------ controller

ArmController::ArmController(const Scenario& scenario)
    : s_(WithDefaults(scenario)),
      model_(s_.arm.model),
      data_(*s_.arm.model),
      filter_(ArmFilterConfig(s_), s_.arm.model->shapes, internal::ObstacleModels(s_)),
      obstacles_(s_.obstacles.size()),
      u_ref_(Eigen::VectorXd::Zero(s_.arm.model->chain.nq())),
      lb_(u_ref_),
      ub_(u_ref_),
      q_min_(s_.arm.model->chain.PositionLowerLimits()),
      q_max_(s_.arm.model->chain.PositionUpperLimits()),
      last_accepted_(s_.obstacles.size(), -1.0) {
  const Scenario& s = s_;
  if (s.estimator.type == EstimatorType::kPoseEkf) ekf_.assign(s.obstacles.size(), PoseEkf(internal::EkfSettings(s, false)));
  if (s.estimator.type == EstimatorType::kKalman) {
    ThrowInputError("estimator.type", "must be pose_ekf or truth for an arm, got kalman");
  }
  const int n = model_->chain.nq();
  robot_.resize(model_->shapes.size());
  for (auto& r : robot_) r.J = Matrix6Xd::Zero(6, n);
}

const FilterOutput& ArmController::Step(const ArmTickInput& in) {
  const Scenario& s = s_;
  const double ahead = s.estimator.predict_steps * s.dt;
  // Estimators.
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    ObstacleState& o = obstacles_[j];
    o.fd_dt = s.dt;
    if (ekf_.empty()) {
      const MotionState& m = in.truth[j];
      o.X_WO = Extrapolate(m.X_WO, m.v_WO, m.w_WO, ahead);
      o.v_WO = m.v_WO;
      o.w_WO = m.w_WO;
      o.Sigma_p.setZero();
      o.X_WO_next = Extrapolate(o.X_WO, o.v_WO, o.w_WO, s.dt);
    }
  }
  if (!ekf_.empty()) {
    for (const PoseMeasurement& m : in.measurements) {
      const MeasurementStatus st = ekf_[m.obstacle].Update(m.t, m.p, m.q);
      counts_.Count(st);
      if (st == MeasurementStatus::kAccepted) last_accepted_[m.obstacle] = m.t;
    }
    for (size_t j = 0; j < obstacles_.size(); ++j) {
      ObstacleState& o = obstacles_[j];
      if (!internal::FillFromPoseEkf(ekf_[j], in.t + ahead, s.dt, IsPoseDangerMode(s.controller.danger), &o)) {
        // No measurement yet: an estimate far away with no motion (h large).
        o.X_WO = Pose(Eigen::Vector3d(1e3, 1e3, 1e3), Eigen::Matrix3d::Identity());
        o.v_WO.setZero();
        o.w_WO.setZero();
        o.Sigma_p.setZero();
        o.Sigma_theta.setZero();
        o.Sigma_ptheta.setZero();
        o.X_WO_next = o.X_WO;
      }
    }
  }
  // Kinematics.
  ForwardKinematics(*model_, data_, in.q);
  for (size_t i = 0; i < robot_.size(); ++i) {
    PrimitiveJacobian(*model_, data_, static_cast<int>(i), robot_[i].J);
    robot_[i].state.X_WR = data_.X_WP[i];
    robot_[i].state.v_WR.noalias() = robot_[i].J.topRows<3>() * in.qdot;
  }
  u_ref_ = s.arm.kp.cwiseProduct(s.arm.qbar - in.q) - s.arm.kd.cwiseProduct(in.qdot);
  const double g = s.arm.joint_limit_gain;
  for (Eigen::Index i = 0; i < u_ref_.size(); ++i) {
    lb_[i] = std::max(-s.arm.qdot_max[i], g * (q_min_[i] - in.q[i]));
    ub_[i] = std::min(s.arm.qdot_max[i], g * (q_max_[i] - in.q[i]));
    if (lb_[i] > ub_[i]) lb_[i] = ub_[i] = 0.5 * (lb_[i] + ub_[i]);  // only outside the limits
  }
  if (s.controller.type == ControllerType::kNone) {
    // No safety filter: the reference within the bounds (the barriers are still evaluated for the log).
    const FilterOutput& f = filter_.Step(robot_, obstacles_, u_ref_, lb_, ub_);
    none_ = f;
    none_.u = u_ref_.cwiseMax(lb_).cwiseMin(ub_);
    none_.status = FilterStatus::kOk;
    none_.qp_status = QpStatus::kSolved;
    none_.max_slack = 0;
    none_.escaped = false;
    return none_;
  }
  return filter_.Step(robot_, obstacles_, u_ref_, lb_, ub_);
}

// ------------------------------------------------------------------ run

namespace {

// The arm's half of the run loop (run_loop.h): the plant (kinematic or
// MuJoCo), the motion capture at its own rate (also between ticks), the
// controller (estimators, kinematics, safety filter).
class ArmHarness final : public internal::RobotHarness {
 public:
  explicit ArmHarness(const Scenario& s)
      : s_(s),
        model_(*s.arm.model),
        n_(model_.chain.nq()),
        P_(model_.num_primitives()),
        plant_(s.plant == PlantType::kMujoco ? MakeMujocoArmPlant(s) : MakeKinematicArmPlant(s)),
        controller_(s),
        truth_data_(model_),
        rng_(s.seed),
        mocap_period_(s.sensor.rate > 0 ? 1.0 / s.sensor.rate : s.dt),
        truth_(s.obstacles.size()),
        last_meas_(s.obstacles.size(), Eigen::Vector3d::Constant(std::nan(""))),
        faults_(s.sensor, s.dt, s.seed),
        estimated_(s.estimator.type != EstimatorType::kTruth),
        u_(Eigen::VectorXd::Zero(n_)) {
    in_.truth.resize(s.obstacles.size());
    for (const Shape& shape : model_.shapes) self_fcl_.push_back(MakeFclShape(shape));
  }

  const std::vector<Shape>& robot_shapes() const override { return model_.shapes; }
  std::vector<std::string> LeadingColumns() const override {
    std::vector<std::string> cols = {"t"};
    for (const char* g : {"q", "qd", "uref", "u"}) {
      for (int i = 0; i < n_; ++i) cols.push_back(std::string(g) + std::to_string(i));
    }
    for (int i = 0; i < P_; ++i) {
      for (const char* f : {"x", "y", "z", "qw", "qx", "qy", "qz"}) cols.push_back("prim" + std::to_string(i) + "_" + f);
    }
    return cols;
  }
  std::vector<std::string> ValueNames() const override { return PairNames(s_); }
  const std::vector<Pose>& RobotPoses() override {
    ForwardKinematics(model_, truth_data_, plant_->q());
    return truth_data_.X_WP;
  }

  void Sense(double t, const std::vector<MotionState>& truth, RunResult* result, const RunOptions& options) override {
    Measure(t);
    in_flight_.PopDue(t, [&](const PoseMeasurement& m) {
      in_.measurements.push_back(m);
      last_meas_[m.obstacle] = m.p;
    });
    in_.t = t;
    in_.q = plant_->q();
    in_.qdot = plant_->qdot();
    for (size_t j = 0; j < truth.size(); ++j) in_.truth[j] = truth[j];
    if (options.record_inputs) result->arm_inputs.push_back(in_);
  }
  void Control() override { f_ = &controller_.Step(in_); }
  internal::TickStatus AfterControl(double) override {
    in_.measurements.clear();
    u_ = f_->u.allFinite() ? f_->u : Eigen::VectorXd::Zero(n_);
    if (first_) hand_y0_ = controller_.robot_data().X_WP[P_ - 1].translation().y();
    first_ = false;
    return {FilterStatusName(f_->status), QpStatusName(f_->qp_status), f_->max_slack, f_->escaped};
  }

  const ObstacleState& estimate(size_t j) const override { return controller_.estimates()[j]; }
  bool has_estimate(size_t j) const override { return controller_.has_estimate(j); }
  double last_accepted(size_t j) const override { return controller_.last_accepted(j); }
  const Eigen::Vector3d& last_measurement(size_t j) const override { return last_meas_[j]; }

  void AppendLeading(double t, std::vector<double>* d) const override {
    d->push_back(t);
    for (const Eigen::VectorXd* v : {&in_.q, &in_.qdot, &controller_.u_ref(), &f_->u}) d->insert(d->end(), v->data(), v->data() + n_);
    for (int i = 0; i < P_; ++i) {
      const Pose& X = controller_.robot_data().X_WP[i];
      const Eigen::Quaterniond q(X.rotation());
      d->insert(d->end(), {X.translation().x(), X.translation().y(), X.translation().z(), q.w(), q.x(), q.y(), q.z()});
    }
  }
  void AppendValues(std::vector<double>* d) const override {
    for (int k = 0; k < f_->num_pairs; ++k) d->push_back(f_->pairs[k].h);
  }
  void UpdateSummary(double, RunSummary* sum) override {
    sum->max_abs_y = std::max(sum->max_abs_y, std::abs(controller_.robot_data().X_WP[P_ - 1].translation().y() - hand_y0_));
    max_joint_deviation_ = std::max(max_joint_deviation_, (in_.q - s_.arm.qbar).cwiseAbs().maxCoeff());
    // Self-collision: the rows' h (exact: the robot's own state is known) and FCL's distance.
    const std::vector<SelfCollisionPair>& pairs = controller_.filter().config().self_pairs;
    for (int k = 0; k < f_->num_self_pairs; ++k) min_h_self_ = std::min(min_h_self_, f_->self[k].h);
    const std::vector<Pose>& X = controller_.robot_data().X_WP;
    for (size_t k = 0; k < pairs.size(); ++k) {
      const double d = FclSignedDistance(self_fcl_[pairs[k].a], X[pairs[k].a], self_fcl_[pairs[k].b], X[pairs[k].b]);
      if (d < min_self_distance_) {
        min_self_distance_ = d;
        min_self_pair_ = static_cast<int>(k);
      }
    }
  }
  void Substep(double t_next, double h) override {
    for (size_t j = 0; j < s_.obstacles.size(); ++j) truth_[j] = Evaluate(s_.obstacles[j].motion, t_next);
    plant_->SetObstacles(truth_);
    plant_->Step(h, u_);
  }
  void BetweenTicks(double t) override { Measure(t); }
  internal::MeasurementCounts Counts() const override {
    internal::MeasurementCounts counts = counts_;
    const internal::MeasurementCounts& c = controller_.measurement_counts();
    counts.delivered = c.delivered;
    counts.accepted = c.accepted;
    counts.rejected_outlier = c.rejected_outlier;
    counts.rejected_invalid = c.rejected_invalid;
    return counts;
  }
  void Finish(const internal::TruthMonitor& truth, RunSummary* sum) override {
    ForwardKinematics(model_, truth_data_, plant_->q());
    sum->final_position = truth_data_.X_WP[P_ - 1].translation();
    ArmRunSummary arm;
    arm.max_joint_deviation = max_joint_deviation_;
    for (int i = 0; i < P_; ++i) {
      const std::string nm = model_.attachments[i].name.empty() ? "r" + std::to_string(i) : model_.attachments[i].name;
      arm.min_h_true_per_primitive.emplace_back(nm, truth.min_h_per_primitive()[i]);
    }
    for (size_t j = 0; j < s_.obstacles.size(); ++j) {
      arm.min_distance_per_obstacle.emplace_back(s_.obstacles[j].name, truth.min_distance_per_obstacle()[j]);
    }
    const std::vector<SelfCollisionPair>& pairs = controller_.filter().config().self_pairs;
    arm.self_pairs = static_cast<int>(pairs.size());
    arm.min_h_self = min_h_self_;
    arm.min_self_distance = min_self_distance_;
    if (min_self_pair_ >= 0) {
      auto name = [&](int i) { return model_.attachments[i].name.empty() ? "r" + std::to_string(i) : model_.attachments[i].name; };
      arm.min_self_pair = name(pairs[min_self_pair_].a) + "/" + name(pairs[min_self_pair_].b);
    }
    sum->arm = std::move(arm);
  }

 private:
  // The motion capture: every measurement due up to t (at its own rate).
  void Measure(double t) {
    const Scenario& s = s_;
    while (next_mocap_ <= t + 1e-12) {
      for (size_t j = 0; j < s.obstacles.size(); ++j) {
        const MotionState m = Evaluate(s.obstacles[j].motion, next_mocap_);
        PoseMeasurement z;
        z.obstacle = static_cast<int>(j);
        z.t = next_mocap_;
        z.p = m.X_WO.translation() + s.sensor.noise_std * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
        const Eigen::Vector3d dth = s.sensor.rotation_noise_std * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
        z.q = internal::NoisyQuaternion(m.X_WO.rotation(), dth);
        const Eigen::Vector3d outlier = faults_.Outlier(false);
        if (!estimated_) {
          last_meas_[j] = z.p;  // logged, not used
          continue;
        }
        if (!faults_.Admit(z.t, outlier, &counts_)) continue;
        z.p += outlier;
        in_flight_.Push(faults_.DeliveryTime(z.t), z);
      }
      next_mocap_ += mocap_period_;
    }
  }

  const Scenario& s_;
  const RobotModel& model_;
  const int n_, P_;
  std::unique_ptr<ArmPlant> plant_;
  ArmController controller_;
  RobotData truth_data_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  const double mocap_period_;
  double next_mocap_ = 0;
  std::vector<MotionState> truth_;
  std::vector<Eigen::Vector3d> last_meas_;
  internal::SensorFaults faults_;
  internal::MeasurementCounts counts_;
  internal::DelayLine<PoseMeasurement> in_flight_;
  const bool estimated_;
  ArmTickInput in_;
  const FilterOutput* f_ = nullptr;
  Eigen::VectorXd u_;
  bool first_ = true;
  double hand_y0_ = 0, max_joint_deviation_ = 0;
  std::vector<FclShape> self_fcl_;  // the robot's primitives for the self-pair distances
  double min_h_self_ = std::numeric_limits<double>::infinity();
  double min_self_distance_ = std::numeric_limits<double>::infinity();
  int min_self_pair_ = -1;
};

}  // namespace

RunResult RunArmScenario(const Scenario& scenario, const RunOptions& options) {
  const Scenario s = WithDefaults(scenario);
  RunResult result;
  ArmHarness harness(s);
  internal::RunLoop(s, harness, options, &result);
  return result;
}

}  // namespace tvcbf::sim
