#include "tvcbf/filter/safety_filter.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void Fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("safety_filter." + field + " " + what);
}

int CountPairs(const std::vector<Shape>& robot, const std::vector<ObstacleModel>& obstacles) {
  int n = 0;
  for (const auto& o : obstacles) n += static_cast<int>(o.shapes.size());
  return n * static_cast<int>(robot.size());
}

bool Finite(const Pose& X) { return X.p_WB.allFinite() && X.R_WB.allFinite(); }

}  // namespace

std::string_view FilterStatusName(FilterStatus s) {
  switch (s) {
    case FilterStatus::kOk: return "ok";
    case FilterStatus::kRelaxed: return "relaxed";
    case FilterStatus::kFallback: return "fallback";
    case FilterStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

SafetyFilter::SafetyFilter(const SafetyFilterConfig& config, std::vector<Shape> robot_shapes,
                           std::vector<ObstacleModel> obstacles)
    : config_(config),
      robot_(std::move(robot_shapes)),
      obstacles_(std::move(obstacles)),
      num_pairs_(CountPairs(robot_, obstacles_)),
      qp_(std::max(config.num_inputs, 1), num_pairs_, config.qp),
      relaxed_(std::max(config.num_inputs, 1) + num_pairs_, num_pairs_, config.qp) {
  const int n = config_.num_inputs;
  if (n < 1) Fail("num_inputs", "must be >= 1, got " + std::to_string(n));
  if (config_.u_min.size() != n) Fail("u_min", "must have num_inputs = " + std::to_string(n) + " entries");
  if (config_.u_max.size() != n) Fail("u_max", "must have num_inputs = " + std::to_string(n) + " entries");
  if (config_.weights.size() == 0) config_.weights = Eigen::VectorXd::Ones(n);
  if (config_.weights.size() != n) Fail("weights", "must have num_inputs = " + std::to_string(n) + " entries");
  for (int i = 0; i < n; ++i) {
    std::ostringstream v;
    v.precision(17);
    v << "[" << i << "]";
    if (std::isnan(config_.u_min[i]) || std::isnan(config_.u_max[i]) || config_.u_min[i] > config_.u_max[i]) {
      std::ostringstream os;
      os.precision(17);
      os << "must satisfy u_min <= u_max, got u_min = " << config_.u_min[i] << ", u_max = " << config_.u_max[i];
      Fail("u_min" + v.str(), os.str());
    }
    if (!std::isfinite(config_.weights[i]) || !(config_.weights[i] > 0)) {
      std::ostringstream os;
      os.precision(17);
      os << "must be finite and > 0, got " << config_.weights[i];
      Fail("weights" + v.str(), os.str());
    }
  }
  if (!std::isfinite(config_.relaxation_weight) || !(config_.relaxation_weight > 0)) {
    Fail("relaxation_weight", "must be finite and > 0, got " + std::to_string(config_.relaxation_weight));
  }
  Validate(config_.params, "safety_filter.params");
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    const std::string where = "obstacles[" + std::to_string(j) + "]";
    if (!obstacles_[j].params) obstacles_[j].params = config_.params;
    Validate(*obstacles_[j].params, where.c_str());
    if (!obstacles_[j].X_OP.empty() && obstacles_[j].X_OP.size() != obstacles_[j].shapes.size()) {
      Fail(where + ".X_OP", "must be empty or have one pose per shape");
    }
    obstacles_[j].X_OP.resize(obstacles_[j].shapes.size());  // empty -> identity poses
  }
  const int P = num_pairs_;
  out_.u = Eigen::VectorXd::Zero(n);
  out_.pairs.resize(P);
  out_.active.assign(P, 0);
  out_.num_pairs = P;
  H_ = config_.weights.asDiagonal();
  g_.resize(n);
  C_.resize(P, n);
  l_.resize(P);
  u_ = Eigen::VectorXd::Constant(P, kInf);
  Hr_ = Eigen::MatrixXd::Zero(n + P, n + P);
  Hr_.topLeftCorner(n, n) = H_;
  Hr_.bottomRightCorner(P, P).diagonal().setConstant(config_.relaxation_weight);
  gr_ = Eigen::VectorXd::Zero(n + P);
  lbr_.resize(n + P);
  ubr_.resize(n + P);
  lbr_.head(n) = config_.u_min;
  ubr_.head(n) = config_.u_max;
  lbr_.tail(P).setZero();
  ubr_.tail(P).setConstant(kInf);
  Cr_ = Eigen::MatrixXd::Zero(P, n + P);
  Cr_.rightCols(P).setIdentity();
  lr_.resize(P);
  ur_ = Eigen::VectorXd::Constant(P, kInf);
  fallback_ = Eigen::VectorXd::Zero(n).cwiseMax(config_.u_min).cwiseMin(config_.u_max);
}

void SafetyFilter::Fallback(FilterStatus status) {
  out_.status = status;
  out_.u = fallback_;
  std::fill(out_.active.begin(), out_.active.end(), 0);
}

const FilterOutput& SafetyFilter::Step(const std::vector<RobotPrimitiveState>& robot,
                                       const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref) {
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
        prim.X_WO = Pose(body.X_WO.ToWorld(X_OP.p_WB), body.X_WO.R_WB * X_OP.R_WB);
        const Eigen::Vector3d r = prim.X_WO.p_WB - body.X_WO.p_WB;
        prim.v_WO = body.v_WO + body.w_WO.cross(r);
        prim.X_WO_next = Pose(body.X_WO_next.ToWorld(X_OP.p_WB), body.X_WO_next.R_WB * X_OP.R_WB);
        PairBarrier& pb = out_.pairs[k];
        pb = EvaluatePair(robot_[i], rp.state, model.shapes[l], prim, opt);
        // grad_robot^T J u >= -gamma h - dh/dt
        C_.row(k).noalias() = pb.grad_robot.transpose() * rp.J;
        l_[k] = -model.params->gamma * pb.h - pb.dhdt;
      }
    }
  }

  g_.noalias() = -(config_.weights.cwiseProduct(u_ref));
  const QpStatus st = qp_.Solve(H_, g_, config_.u_min, config_.u_max, C_, l_, u_);
  out_.qp_status = st;
  if (st == QpStatus::kSolved) {
    out_.status = FilterStatus::kOk;
    out_.u = qp_.result().x;
    const Eigen::VectorXd& z = qp_.result().z_constraints;
    for (int p = 0; p < num_pairs_; ++p) out_.active[p] = z[p] != 0;
  } else if (st == QpStatus::kPrimalInfeasible) {
    gr_.head(n) = g_;
    Cr_.leftCols(n) = C_;
    lr_ = l_;
    const QpStatus sr = relaxed_.Solve(Hr_, gr_, lbr_, ubr_, Cr_, lr_, ur_);
    out_.qp_status = sr;
    if (sr != QpStatus::kSolved) {
      Fallback(FilterStatus::kFallback);
      return out_;
    }
    out_.status = FilterStatus::kRelaxed;
    out_.u = relaxed_.result().x.head(n);
    out_.max_slack = relaxed_.result().x.tail(num_pairs_).maxCoeff();
    const Eigen::VectorXd& z = relaxed_.result().z_constraints;
    for (int p = 0; p < num_pairs_; ++p) out_.active[p] = z[p] != 0;
  } else {
    Fallback(FilterStatus::kFallback);
    return out_;
  }
  if (!out_.u.allFinite()) Fallback(FilterStatus::kFallback);
  return out_;
}

}  // namespace tvcbf
