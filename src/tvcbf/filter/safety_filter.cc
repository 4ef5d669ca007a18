#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/common/check.h"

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
      qp_(config.num_inputs, num_pairs_, QpConfig(config), "safety_filter") {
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
  const int P = num_pairs_;
  out_.u = qp_.fallback_command();
  out_.pairs.resize(P);
  out_.active.assign(P, 0);
  out_.num_pairs = P;
  C_.resize(P, n);
  l_.resize(P);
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

  const FilterStatus st = qp_.Solve(u_ref, C_, l_, u_min, u_max);
  out_.status = st;
  out_.qp_status = qp_.qp_status();
  out_.u = qp_.u();
  out_.max_slack = qp_.max_slack();
  out_.active = qp_.active();
  return out_;
}

}  // namespace tvcbf
