#include "tvcbf/sim/arm_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/sim/fcl_geometry.h"
#include "tvcbf/sim/run_util.h"

namespace tvcbf::sim {
namespace {

SafetyFilterConfig FilterConfig(const Scenario& s) {
  SafetyFilterConfig c;
  c.num_inputs = s.arm.model->chain.nq();
  c.params = s.controller.params;
  c.u_min = -s.arm.qdot_max;
  c.u_max = s.arm.qdot_max;
  c.dhdt = s.controller.dhdt;
  c.danger = s.controller.danger;
  c.inflation = s.controller.inflation;
  c.relaxation_weight = s.controller.relaxation_weight;
  return c;
}

PoseEkfSettings EkfSettings(const Scenario& s) {
  PoseEkfSettings k;
  const double sp = std::max(s.sensor.noise_std, 1e-4), sr = std::max(s.sensor.rotation_noise_std, 1e-4);
  k.position_measurement_covariance = sp * sp * Eigen::Matrix3d::Identity();
  k.rotation_measurement_covariance = sr * sr * Eigen::Matrix3d::Identity();
  k.acceleration_noise_density = s.estimator.process_noise * Eigen::Matrix3d::Identity();
  k.angular_acceleration_noise_density = s.estimator.angular_process_noise * Eigen::Matrix3d::Identity();
  k.initial_velocity_std = s.estimator.initial_velocity_std;
  k.initial_angular_velocity_std = s.estimator.initial_angular_velocity_std;
  if (s.estimator.gate_chi2 > 0) k.gate_chi2 = s.estimator.gate_chi2;
  return k;
}

Pose Extrapolate(const Pose& X, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double dt) {
  return Pose(X.p_WB + dt * v, ExpSO3(dt * w) * X.R_WB);
}

using internal::PrimitivePose;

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

}  // namespace

std::unique_ptr<ArmPlant> MakeKinematicArmPlant(const Scenario& s) { return std::make_unique<KinematicArmPlant>(s); }

// ------------------------------------------------------------------ controller

ArmController::ArmController(const Scenario& s)
    : s_(&s),
      model_(s.arm.model),
      data_(*s.arm.model),
      filter_(FilterConfig(s), s.arm.model->shapes, internal::ObstacleModels(s)),
      obstacles_(s.obstacles.size()),
      u_ref_(Eigen::VectorXd::Zero(s.arm.model->chain.nq())),
      lb_(u_ref_),
      ub_(u_ref_),
      q_min_(s.arm.model->chain.PositionLowerLimits()),
      q_max_(s.arm.model->chain.PositionUpperLimits()),
      last_accepted_(s.obstacles.size(), -1.0) {
  if (s.estimator.type == EstimatorType::kPoseEkf) ekf_.assign(s.obstacles.size(), PoseEkf(EkfSettings(s)));
  if (s.estimator.type == EstimatorType::kKalman) {
    throw std::invalid_argument("estimator.type must be pose_ekf or truth for an arm, got kalman");
  }
  const int n = model_->chain.nq();
  robot_.resize(model_->shapes.size());
  for (auto& r : robot_) r.J = Matrix6Xd::Zero(6, n);
}

const FilterOutput& ArmController::Step(const ArmTickInput& in) {
  const Scenario& s = *s_;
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
      const auto e = ekf_[j].PredictAt(in.t + ahead);
      if (!e) {
        // No measurement yet: an estimate far away with no motion (h large).
        o.X_WO = Pose(Eigen::Vector3d(1e3, 1e3, 1e3), Eigen::Matrix3d::Identity());
        o.v_WO.setZero();
        o.w_WO.setZero();
        o.Sigma_p.setZero();
        o.X_WO_next = o.X_WO;
        continue;
      }
      o.X_WO = e->pose();
      o.v_WO = e->velocity;
      o.w_WO = e->angular_velocity;
      o.Sigma_p = e->position_covariance();
      o.X_WO_next = Extrapolate(o.X_WO, o.v_WO, o.w_WO, s.dt);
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
    return none_;
  }
  return filter_.Step(robot_, obstacles_, u_ref_, lb_, ub_);
}

// ------------------------------------------------------------------ run

RunResult RunArmScenario(const Scenario& s, const RunOptions& options) {
  RunResult result;
  RunLog& log = result.log;
  RunSummary& sum = result.summary;
  sum.scenario = s.name;
  sum.controller = ControllerName(s.controller);
  sum.seed = s.seed;
  const RobotModel& model = *s.arm.model;
  const int n = model.chain.nq();
  const int P = model.num_primitives();

  std::unique_ptr<ArmPlant> plant = s.plant == PlantType::kMujoco ? MakeMujocoArmPlant(s) : MakeKinematicArmPlant(s);
  ArmController controller(s);
  RobotData truth_data(model);
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  // Ground-truth pairs.
  struct Pair {
    int robot, obstacle, primitive;
    FclShape fa, fb;
  };
  std::vector<Pair> pairs;
  std::vector<std::vector<Pose>> X_OP(s.obstacles.size());
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    X_OP[j] = s.obstacles[j].X_OP;
    X_OP[j].resize(s.obstacles[j].shapes.size());
  }
  for (int i = 0; i < P; ++i) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      for (size_t l = 0; l < s.obstacles[j].shapes.size(); ++l) {
        pairs.push_back({i, static_cast<int>(j), static_cast<int>(l), MakeFclShape(model.shapes[i]),
                         MakeFclShape(s.obstacles[j].shapes[l])});
      }
    }
  }
  const std::vector<std::string> pair_names = PairNames(s);

  // Columns.
  auto& cols = log.columns;
  cols = {"t"};
  for (const char* g : {"q", "qd", "uref", "u"}) {
    for (int i = 0; i < n; ++i) cols.push_back(std::string(g) + std::to_string(i));
  }
  const char* pose_fields[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  for (int i = 0; i < P; ++i) {
    for (const char* f : pose_fields) cols.push_back("prim" + std::to_string(i) + "_" + f);
  }
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    const std::string o = "obs" + std::to_string(j) + "_";
    for (const char* f : pose_fields) cols.push_back(o + f);
    for (const char* f : pose_fields) cols.push_back(o + "est_" + f);
    for (const char* f : {"vx", "vy", "vz"}) cols.push_back(o + "est_" + f);
    for (const char* f : {"x", "y", "z"}) cols.push_back(o + "meas_" + f);
    cols.push_back(o + "est_std");
    cols.push_back(o + "meas_age");
  }
  for (const auto& nme : pair_names) cols.push_back("h_ctrl_" + nme);
  for (const auto& nme : pair_names) cols.push_back("h_true_" + nme);
  for (const auto& nme : pair_names) cols.push_back("dist_" + nme);
  cols.push_back("step_us");
  cols.push_back("max_slack");

  const int ticks = static_cast<int>(std::floor(s.duration / s.dt + 1e-9)) + 1;
  log.data.reserve(static_cast<size_t>(ticks) * cols.size());
  std::vector<double> step_us;
  step_us.reserve(ticks);
  std::vector<double> h_true(pairs.size()), dist(pairs.size());
  std::vector<double> min_h_prim(P, std::numeric_limits<double>::infinity());
  std::vector<double> min_d_obs(s.obstacles.size(), std::numeric_limits<double>::infinity());
  sum.min_distance = std::numeric_limits<double>::infinity();
  sum.min_h_true = std::numeric_limits<double>::infinity();
  const double beta = s.controller.params.beta;
  const double h = s.dt / s.plant_substeps;
  const double mocap_period = s.sensor.rate > 0 ? 1.0 / s.sensor.rate : s.dt;
  double next_mocap = 0;
  std::vector<MotionState> truth(s.obstacles.size());
  std::vector<Eigen::Vector3d> last_meas(s.obstacles.size(), Eigen::Vector3d::Constant(std::nan("")));
  internal::SensorFaults faults(s.sensor, s.dt, s.seed);
  internal::MeasurementCounts counts;
  internal::DelayLine<PoseMeasurement> in_flight;
  const bool estimated = s.estimator.type != EstimatorType::kTruth;
  const double ahead = s.estimator.predict_steps * s.dt;
  internal::EstimateQuality quality(s.controller.params.k);
  int unsafe_ticks = 0;
  bool h_true_nan = false;
  ArmTickInput in;
  in.truth.resize(s.obstacles.size());
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  double hand_y0 = 0;

  // Truth at the plant's state and time t: FCL distances (and h at ticks).
  auto check = [&](double t, bool full) {
    for (size_t j = 0; j < s.obstacles.size(); ++j) truth[j] = Evaluate(s.obstacles[j].motion, t);
    ForwardKinematics(model, truth_data, plant->q());
    double md = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < pairs.size(); ++k) {
      const Pair& pr = pairs[k];
      const Pose& X_WA = truth_data.X_WP[pr.robot];
      const Pose X_WB = PrimitivePose(truth[pr.obstacle].X_WO, X_OP[pr.obstacle][pr.primitive]);
      const double d = FclSignedDistance(pr.fa, X_WA, pr.fb, X_WB);
      md = std::min(md, d);
      min_d_obs[pr.obstacle] = std::min(min_d_obs[pr.obstacle], d);
      if (full) {
        dist[k] = d;
        const ScalingResult r = ComputeScaling(model.shapes[pr.robot], X_WA, s.obstacles[pr.obstacle].shapes[pr.primitive],
                                               X_WB, ScalingSettings{});
        h_true[k] = r.ok() ? r.alpha - beta : std::numeric_limits<double>::quiet_NaN();
        min_h_prim[pr.robot] = std::min(min_h_prim[pr.robot], h_true[k]);
      }
    }
    sum.min_distance = std::min(sum.min_distance, md);
    if (md <= 0 && !sum.collided) {
      sum.collided = true;
      sum.first_collision_time = t;
    }
  };
  auto measure = [&](double t) {
    while (next_mocap <= t + 1e-12) {
      for (size_t j = 0; j < s.obstacles.size(); ++j) {
        const MotionState m = Evaluate(s.obstacles[j].motion, next_mocap);
        PoseMeasurement z;
        z.obstacle = static_cast<int>(j);
        z.t = next_mocap;
        z.p = m.X_WO.p_WB + s.sensor.noise_std * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
        const Eigen::Vector3d dth = s.sensor.rotation_noise_std * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
        const Eigen::Quaterniond qz(ExpSO3(dth) * m.X_WO.R_WB);
        z.q = Eigen::Vector4d(qz.w(), qz.x(), qz.y(), qz.z());
        const Eigen::Vector3d outlier = faults.Outlier(false);
        if (!estimated) {
          last_meas[j] = z.p;  // logged, not used
          continue;
        }
        ++counts.taken;
        if (faults.Dropped(z.t)) {
          ++counts.dropped;
          continue;
        }
        if (faults.any_outliers() && outlier.squaredNorm() > 0) ++counts.outliers;
        z.p += outlier;
        in_flight.Push(faults.DeliveryTime(z.t), z);
      }
      next_mocap += mocap_period;
    }
  };

  for (int it = 0; it < ticks; ++it) {
    const double t = it * s.dt;
    check(t, true);
    bool unsafe = false;
    for (double v : h_true) {
      if (v < sum.min_h_true) {
        sum.min_h_true = v;
        sum.min_h_true_time = t;
      }
      if (!(v >= 0)) unsafe = true;
      if (std::isnan(v)) h_true_nan = true;
    }
    unsafe_ticks += unsafe;
    measure(t);
    in_flight.PopDue(t, [&](const PoseMeasurement& m) {
      in.measurements.push_back(m);
      last_meas[m.obstacle] = m.p;
    });
    in.t = t;
    in.q = plant->q();
    in.qdot = plant->qdot();
    for (size_t j = 0; j < truth.size(); ++j) in.truth[j] = truth[j];
    if (options.record_inputs) result.arm_inputs.push_back(std::make_shared<ArmTickInput>(in));
    const auto t0 = std::chrono::steady_clock::now();
    const FilterOutput& f = controller.Step(in);
    const auto t1 = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    step_us.push_back(us);
    in.measurements.clear();
    u = f.u.allFinite() ? f.u : Eigen::VectorXd::Zero(n);
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      if (!estimated || !controller.has_estimate(j)) continue;
      const ObstacleState& o = controller.estimates()[j];
      quality.Add(o.X_WO.p_WB, o.Sigma_p, Evaluate(s.obstacles[j].motion, t + ahead).X_WO.p_WB);
    }
    if (it == 0) hand_y0 = controller.robot_data().X_WP[P - 1].p_WB.y();
    // Log.
    auto& d = log.data;
    d.push_back(t);
    for (const Eigen::VectorXd* v : std::initializer_list<const Eigen::VectorXd*>{&in.q, &in.qdot, &controller.u_ref(), &f.u}) d.insert(d.end(), v->data(), v->data() + n);
    for (int i = 0; i < P; ++i) {
      const Pose& X = controller.robot_data().X_WP[i];
      const Eigen::Quaterniond q(X.R_WB);
      d.insert(d.end(), {X.p_WB.x(), X.p_WB.y(), X.p_WB.z(), q.w(), q.x(), q.y(), q.z()});
    }
    for (size_t j = 0; j < s.obstacles.size(); ++j) {
      for (const Pose* X : std::initializer_list<const Pose*>{&truth[j].X_WO, &controller.estimates()[j].X_WO}) {
        const Eigen::Quaterniond q(X->R_WB);
        d.insert(d.end(), {X->p_WB.x(), X->p_WB.y(), X->p_WB.z(), q.w(), q.x(), q.y(), q.z()});
      }
      const Eigen::Vector3d& v = controller.estimates()[j].v_WO;
      d.insert(d.end(), {v.x(), v.y(), v.z(), last_meas[j].x(), last_meas[j].y(), last_meas[j].z()});
      d.push_back(estimated && controller.has_estimate(j) ? internal::LargestStd(controller.estimates()[j].Sigma_p) : 0.0);
      d.push_back(controller.last_accepted(j) >= 0 ? t - controller.last_accepted(j) : -1.0);
    }
    for (int k = 0; k < f.num_pairs; ++k) d.push_back(f.pairs[k].h);
    d.insert(d.end(), h_true.begin(), h_true.end());
    d.insert(d.end(), dist.begin(), dist.end());
    d.push_back(us);
    d.push_back(f.max_slack);
    log.qp_status.emplace_back(QpStatusName(f.qp_status));
    log.status.emplace_back(FilterStatusName(f.status));
    ++sum.qp_status_counts[std::string(QpStatusName(f.qp_status))];
    ++sum.status_counts[std::string(FilterStatusName(f.status))];
    sum.max_slack = std::max(sum.max_slack, f.max_slack);
    sum.max_abs_y = std::max(sum.max_abs_y, std::abs(controller.robot_data().X_WP[P - 1].p_WB.y() - hand_y0));
    sum.max_joint_deviation = std::max(sum.max_joint_deviation, (in.q - s.arm.qbar).cwiseAbs().maxCoeff());
    if (it + 1 == ticks) break;
    // Plant, with the collision check and the mocap at every substep.
    for (int k = 1; k <= s.plant_substeps; ++k) {
      for (size_t j = 0; j < s.obstacles.size(); ++j) truth[j] = Evaluate(s.obstacles[j].motion, t + k * h);
      plant->SetObstacles(truth);
      plant->Step(h, u);
      if (k < s.plant_substeps) {
        check(t + k * h, false);
        measure(t + k * h);
      }
    }
  }
  sum.ticks = ticks;
  sum.unsafe_tick_fraction = static_cast<double>(unsafe_ticks) / ticks;
  if (estimated) {
    const internal::MeasurementCounts& c = controller.measurement_counts();
    counts.delivered = c.delivered;
    counts.accepted = c.accepted;
    counts.rejected_outlier = c.rejected_outlier;
    counts.rejected_invalid = c.rejected_invalid;
    sum.measurement_counts = counts.ToMap();
  }
  sum.max_position_error = quality.max_error();
  sum.mahalanobis_coverage = quality.coverage();
  ForwardKinematics(model, truth_data, plant->q());
  sum.final_position = truth_data.X_WP[P - 1].p_WB;
  sum.step_time_us = internal::SummarizeStepTimes(step_us);
  for (int i = 0; i < P; ++i) {
    const std::string nm = model.attachments[i].name.empty() ? "r" + std::to_string(i) : model.attachments[i].name;
    sum.min_h_true_per_primitive.emplace_back(nm, min_h_prim[i]);
  }
  for (size_t j = 0; j < s.obstacles.size(); ++j) sum.min_distance_per_obstacle.emplace_back(s.obstacles[j].name, min_d_obs[j]);
  if (h_true_nan) sum.min_h_true = std::nan("");  // a failed solve at the true poses: not known to be safe
  if (pairs.empty()) sum.min_distance = sum.min_h_true = 0;
  return result;
}

}  // namespace tvcbf::sim
