#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tvcbf {
namespace {


int CountPairs(const std::vector<Shape>& robot, const std::vector<ObstacleModel>& obstacles) {
  int n = 0;
  for (const auto& o : obstacles) n += static_cast<int>(o.shapes.size());
  return n * static_cast<int>(robot.size());
}

bool Finite(const Pose& X) { return X.translation().allFinite() && X.rotation().allFinite(); }

}  // namespace

CbfQpSettings SafetyFilter::QpConfig(const SafetyFilterConfig& c) {
  CbfQpSettings q;
  q.u_min = c.u_min;
  q.u_max = c.u_max;
  q.weights = c.weights;
  q.relaxation_weight = c.relaxation_weight;
  q.qp = c.qp;
  return q;
}

SafetyFilter::SafetyFilter(const SafetyFilterConfig& config, std::vector<Shape> robot_shapes,
                           std::vector<ObstacleModel> obstacles)
    : config_(config),
      robot_(std::move(robot_shapes)),
      obstacles_(std::move(obstacles)),
      num_pairs_(CountPairs(robot_, obstacles_)),
      num_self_(static_cast<int>(config.self_pairs.size())),
      qp_(config.num_inputs, num_pairs_ + num_self_, QpConfig(config), "safety_filter") {
  const int n = config_.num_inputs;
  config_.weights = qp_.settings().weights;
  Validate(config_.params, "safety_filter.params");
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    const std::string where = "obstacles[" + std::to_string(j) + "]";
    if (!obstacles_[j].params) obstacles_[j].params = config_.params;
    Validate(*obstacles_[j].params, where.c_str());
    if (!obstacles_[j].X_OP.empty() && obstacles_[j].X_OP.size() != obstacles_[j].shapes.size()) {
      ThrowInputError("safety_filter." + where + ".X_OP", "must be empty or have one pose per shape");
    }
    obstacles_[j].X_OP.resize(obstacles_[j].shapes.size());  // empty -> identity poses
  }
  // Self-collision rows: gamma, beta default to the global ones.
  if (!config_.self_gamma) config_.self_gamma = config_.params.gamma;
  if (!config_.self_beta) config_.self_beta = config_.params.beta;
  TVCBF_THROW_UNLESS(std::isfinite(*config_.self_gamma) && *config_.self_gamma > 0, "safety_filter.self_gamma",
                     "must be finite and > 0, got " + FormatNumber(*config_.self_gamma));
  TVCBF_THROW_UNLESS(std::isfinite(*config_.self_beta) && *config_.self_beta > 0, "safety_filter.self_beta",
                     "must be finite and > 0, got " + FormatNumber(*config_.self_beta));
  const int num_robot = static_cast<int>(robot_.size());
  for (int s = 0; s < num_self_; ++s) {
    const SelfCollisionPair& sp = config_.self_pairs[static_cast<size_t>(s)];
    const std::string where = "safety_filter.self_pairs[" + std::to_string(s) + "]";
    const std::string range = "must be in [0, " + std::to_string(num_robot) + ") (a robot primitive), got ";
    TVCBF_THROW_UNLESS(sp.a >= 0 && sp.a < num_robot, where + ".a", range + std::to_string(sp.a));
    TVCBF_THROW_UNLESS(sp.b >= 0 && sp.b < num_robot, where + ".b", range + std::to_string(sp.b));
    TVCBF_THROW_UNLESS(sp.a != sp.b, where, "must pair two different primitives, got a = b = " + std::to_string(sp.a));
  }
  const int P = num_pairs_;
  const int M = num_pairs_ + num_self_;
  out_.u = qp_.fallback_command();
  out_.pairs.resize(P);
  out_.self.resize(num_self_);
  out_.active.assign(M, 0);
  out_.num_pairs = P;
  out_.num_self_pairs = num_self_;
  C_.resize(M, n);
  l_.resize(M);
}

void SafetyFilter::Fallback(FilterStatus status) {
  qp_.SetFallback(status);
  out_.status = status;
  out_.u = qp_.fallback_command();
  std::fill(out_.active.begin(), out_.active.end(), 0);
}

const FilterOutput& SafetyFilter::Step(const std::vector<RobotPrimitiveState>& robot,
                                       const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref) {
  return Step(robot, obstacles, u_ref, config_.u_min, config_.u_max);
}

const FilterOutput& SafetyFilter::Step(const std::vector<RobotPrimitiveState>& robot,
                                       const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref,
                                       const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max) {
  const int n = config_.num_inputs;
  out_.max_slack = 0;
  out_.qp_status = QpStatus::kInvalidInput;
  // Input checks: sizes and finiteness.
  bool valid = robot.size() == robot_.size() && obstacles.size() == obstacles_.size() && u_ref.size() == n &&
               u_ref.allFinite();
  for (size_t i = 0; valid && i < robot.size(); ++i) {
    valid = robot[i].J.cols() == n && robot[i].J.allFinite() && Finite(robot[i].state.X_WR) &&
            robot[i].state.v_WR.allFinite();
  }
  for (size_t j = 0; valid && j < obstacles.size(); ++j) {
    const ObstacleState& o = obstacles[j];
    valid = Finite(o.X_WO) && o.v_WO.allFinite() && o.w_WO.allFinite() && o.Sigma_p.allFinite();
  }
  if (!valid) {
    Fallback(FilterStatus::kInvalidInput);
    return out_;
  }

  // Barrier rows.
  PairOptions opt;
  opt.dhdt = config_.dhdt;
  opt.danger = config_.danger;
  opt.inflation = config_.inflation;
  opt.scaling = config_.scaling;
  int k = 0;
  for (size_t i = 0; i < robot_.size(); ++i) {
    const RobotPrimitiveState& rp = robot[i];
    for (size_t j = 0; j < obstacles_.size(); ++j) {
      const ObstacleModel& model = obstacles_[j];
      const ObstacleState& body = obstacles[j];
      opt.params = *model.params;
      for (size_t l = 0; l < model.shapes.size(); ++l, ++k) {
        // The primitive's pose and motion from the body's.
        ObstacleState prim = body;
        const Pose& X_OP = model.X_OP[l];
        prim.X_WO = body.X_WO * X_OP;
        const Eigen::Vector3d r = prim.X_WO.translation() - body.X_WO.translation();
        prim.v_WO = body.v_WO + body.w_WO.cross(r);
        prim.X_WO_next = body.X_WO_next * X_OP;
        PairBarrier& pb = out_.pairs[k];
        pb = EvaluatePair(robot_[i], rp.state, model.shapes[l], prim, opt);
        // grad_robot^T J u >= -gamma h - dh/dt
        C_.row(k).noalias() = pb.grad_robot.transpose() * rp.J;
        l_[k] = -model.params->gamma * pb.h - pb.dhdt;
      }
    }
  }
  // Self-collision rows (time-invariant): (grad_A^T J_a + grad_B^T J_b) u >= -gamma h.
  const double self_gamma = *config_.self_gamma;
  const double self_beta = *config_.self_beta;
  for (int s = 0; s < num_self_; ++s, ++k) {
    const SelfCollisionPair& sp = config_.self_pairs[static_cast<size_t>(s)];
    const RobotPrimitiveState& ra = robot[static_cast<size_t>(sp.a)];
    const RobotPrimitiveState& rb = robot[static_cast<size_t>(sp.b)];
    const ScalingResult r = ComputeScaling(robot_[static_cast<size_t>(sp.a)], ra.state.X_WR,
                                           robot_[static_cast<size_t>(sp.b)], rb.state.X_WR, config_.scaling);
    SelfPairBarrier& sb = out_.self[static_cast<size_t>(s)];
    if (r.ok()) {
      sb.status = PairStatus::kOk;
      sb.alpha = r.alpha;
      sb.h = r.alpha - self_beta;
      sb.grad_a = r.grad_A;
      sb.grad_b = r.grad_B;
    } else {
      // As EvaluatePair on a failed solve: treated as a collision.
      sb.status = PairStatus::kScalingFailed;
      sb.alpha = 0;
      sb.h = -self_beta;
      sb.grad_a.setZero();
      sb.grad_b.setZero();
    }
    C_.row(k).noalias() = sb.grad_a.transpose() * ra.J;
    C_.row(k).noalias() += sb.grad_b.transpose() * rb.J;
    l_[k] = -self_gamma * sb.h;
  }

  const FilterStatus st = qp_.Solve(u_ref, C_, l_, u_min, u_max);
  out_.status = st;
  out_.qp_status = qp_.qp_status();
  out_.u = qp_.u();
  out_.max_slack = qp_.max_slack();
  out_.active = qp_.active();
  return out_;
}

}  // namespace tvcbf
