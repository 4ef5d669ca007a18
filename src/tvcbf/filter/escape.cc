#include "tvcbf/filter/escape.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

}  // namespace

void Validate(const EscapeSettings& s, const char* where) {
  const std::string w(where);
  if (EnumName(s.mode) == "unknown") {
    ThrowInputError(w + ".escape", "must be one of " + EnumNameList<EscapeMode>() + ", got " +
                                       std::to_string(static_cast<int>(s.mode)));
  }
  TVCBF_THROW_UNLESS(std::isfinite(s.horizon) && s.horizon > 0, w + ".escape_horizon",
                     "must be finite and > 0 (seconds), got " + FormatNumber(s.horizon));
  TVCBF_THROW_UNLESS(s.steps >= 1 && s.steps <= 100, w + ".escape_steps",
                     "must be an integer in [1, 100], got " + std::to_string(s.steps));
  TVCBF_THROW_UNLESS(!std::isnan(s.speed) && s.speed > 0, w + ".escape_speed",
                     "must be > 0 (inf: the input bounds), got " + FormatNumber(s.speed));
  TVCBF_THROW_UNLESS(std::isfinite(s.trust) && s.trust >= 0, w + ".escape_trust",
                     "must be finite and >= 0, got " + FormatNumber(s.trust));
  TVCBF_THROW_UNLESS(std::isfinite(s.hysteresis) && s.hysteresis >= 0, w + ".escape_hysteresis",
                     "must be finite and >= 0, got " + FormatNumber(s.hysteresis));
  TVCBF_THROW_UNLESS(s.max_solves >= 1, w + ".escape_max_solves",
                     "must be an integer >= 1, got " + std::to_string(s.max_solves));
}

EscapePlanner::EscapePlanner(int n, const EscapeSettings& settings, std::vector<Shape> robot,
                             std::vector<EscapeObstacle> obstacles, std::vector<std::pair<int, int>> self_pairs,
                             double self_beta, const ScalingSettings& scaling)
    : n_(n),
      settings_(settings),
      robot_(std::move(robot)),
      obstacles_(std::move(obstacles)),
      self_(std::move(self_pairs)),
      self_beta_(self_beta),
      scaling_(scaling) {
  Validate(settings_, "safety_filter");
  scaling_.compute_gradients = false;
  for (const Shape& s : robot_) robot_bounds_.push_back({s.bounding_radius(), s.inscribed_radius()});
  for (const EscapeObstacle& o : obstacles_) {
    TVCBF_THROW_UNLESS(o.X_OP.size() == o.shapes.size(), "escape.obstacles.X_OP", "must have one pose per shape");
    for (const Shape& s : o.shapes) {
      obs_bounds_.push_back({s.bounding_radius(), s.inscribed_radius()});
      obs_beta_.push_back(o.beta);
    }
  }
  num_obs_prims_ = static_cast<int>(obs_bounds_.size());
  obs_pred_.resize(static_cast<size_t>(settings_.steps) * static_cast<size_t>(num_obs_prims_));
  robot_pred_.resize(robot_.size());
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    for (size_t l = 0; l < obstacles_[j].shapes.size(); ++l) obs_shape_.emplace_back(j, l);
  }
  candidates_.resize(n_, MaxCandidates(n_));
  u0_.resize(n_);
  best_.resize(n_);
  dir_.resize(n_);
}

void EscapePlanner::PredictObstacles(const std::vector<ObstacleState>& obstacles) {
  const double dt = settings_.horizon / settings_.steps;
  for (int m = 1; m <= settings_.steps; ++m) {
    const double t = m * dt;
    size_t q = static_cast<size_t>(m - 1) * static_cast<size_t>(num_obs_prims_);
    for (size_t j = 0; j < obstacles_.size(); ++j) {
      const ObstacleState& o = obstacles[j];
      const Pose X_WO(o.X_WO.translation() + t * o.v_WO, ExpSO3(t * o.w_WO) * o.X_WO.rotation());
      for (const Pose& X_OP : obstacles_[j].X_OP) obs_pred_[q++] = X_WO * X_OP;
    }
  }
}

double EscapePlanner::Evaluate(const std::vector<RobotPrimitiveState>& robot, const Eigen::Ref<const Eigen::VectorXd>& u, double bar,
                               bool inclusive) {
  // Abandoned once the score cannot beat bar (inclusive: cannot exceed it).
  const auto lost = [&](double v) { return inclusive ? v <= bar : v < bar; };
  const double dt = settings_.horizon / settings_.steps;
  const size_t num_robot = robot_.size();
  double score = kInf;
  for (int m = 1; m <= settings_.steps; ++m) {
    const double t = m * dt;
    for (size_t i = 0; i < num_robot; ++i) {
      const auto& J = robot[i].J;
      const Pose& X = robot[i].state.X_WR;
      const Eigen::Vector3d v = J.topRows<3>() * u;
      const Eigen::Vector3d w = J.bottomRows<3>() * u;
      robot_pred_[i] = Pose(X.translation() + t * v, ExpSO3(t * w) * X.rotation());
    }
    const Pose* obs = obs_pred_.data() + static_cast<size_t>(m - 1) * static_cast<size_t>(num_obs_prims_);
    // One pair: shapes A at X_A, B at X_B, bounds, beta. False: abandoned (score set).
    const auto pair = [&](const Shape& a, const Pose& X_A, const Bounds& A, const Shape& b, const Pose& X_B,
                          const Bounds& B, double beta) {
      const double z = (X_A.translation() - X_B.translation()).norm();
      if (z / (A.R + B.R) - beta >= score) return true;  // cannot lower the minimum: not solved
      const double rho = A.rho + B.rho;
      if (rho > 0 && lost(z / rho - beta)) {
        score = z / rho - beta;  // the score is at most this upper bound
        return false;
      }
      if (solves_ >= settings_.max_solves) {
        score = -kInf;  // the budget is spent: not scored
        return false;
      }
      ++solves_;
      const ScalingResult r = ComputeScaling(a, X_A, b, X_B, scaling_);
      const double h = r.ok() && std::isfinite(r.alpha) ? r.alpha - beta : -beta;  // a failed solve counts as a collision
      score = std::min(score, h);
      return !lost(score);
    };
    for (size_t i = 0; i < num_robot; ++i) {
      for (int q = 0; q < num_obs_prims_; ++q) {
        const size_t qq = static_cast<size_t>(q);
        Pose X_B = obs[q];
        if (offsets_) X_B.translation() += (*offsets_)[i * static_cast<size_t>(num_obs_prims_) + qq];
        if (!pair(robot_[i], robot_pred_[i], robot_bounds_[i], obstacles_[obs_shape_[qq].first].shapes[obs_shape_[qq].second], X_B, obs_bounds_[qq], obs_beta_[qq])) {
          return score;
        }
      }
    }
    for (const auto& [a, b] : self_) {
      const size_t ia = static_cast<size_t>(a), ib = static_cast<size_t>(b);
      if (!pair(robot_[ia], robot_pred_[ia], robot_bounds_[ia], robot_[ib], robot_pred_[ib], robot_bounds_[ib],
                self_beta_)) {
        return score;
      }
    }
  }
  return score;
}

double EscapePlanner::Score(const std::vector<RobotPrimitiveState>& robot, const Eigen::VectorXd& u, double floor) {
  return Evaluate(robot, u, floor, false);
}

void EscapePlanner::AddRay(const Eigen::VectorXd& d, const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max) {
  double s = settings_.speed;
  for (int c = 0; c < n_; ++c) {
    if (d[c] > 0) s = std::min(s, (u_max[c] - u0_[c]) / d[c]);
    if (d[c] < 0) s = std::min(s, (u_min[c] - u0_[c]) / d[c]);
  }
  if (!(std::isfinite(s) && s > 0)) return;
  candidates_.col(num_cand_++) = (u0_ + s * d).cwiseMax(u_min).cwiseMin(u_max);  // in U despite rounding
}

int EscapePlanner::Plan(const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
                        const Eigen::VectorXd& u_relaxed, const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                        int num_rows, const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max,
                        const Eigen::VectorXd* previous, const std::vector<Eigen::Vector3d>* offsets) {
  solves_ = 0;
  num_candidates_ = 0;
  offsets_ = offsets;
  // u0: the point of U nearest to zero.
  for (int c = 0; c < n_; ++c) u0_[c] = std::clamp(0.0, u_min[c], u_max[c]);
  num_cand_ = 0;
  if (previous) candidates_.col(num_cand_++) = previous->cwiseMax(u_min).cwiseMin(u_max);
  relaxed_index_ = num_cand_;
  candidates_.col(num_cand_++) = u_relaxed;
  candidates_.col(num_cand_++) = u0_;
  if (n_ == 2) {
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * kPi * k / 16;
      dir_ << std::cos(a), std::sin(a);
      for (int c = 0; c < 2; ++c) {
        if (std::abs(dir_[c]) < 1e-12) dir_[c] = 0;  // cos(pi / 2) is 6e-17, not 0: keep the axis rays exact
      }
      AddRay(dir_, u_min, u_max);
    }
  } else {
    for (int c = 0; c < n_; ++c) {
      for (double sign : {1.0, -1.0}) {
        dir_.setZero();
        dir_[c] = sign;
        AddRay(dir_, u_min, u_max);
      }
    }
  }
  // The ascent ray: the sum of the unit normals of the rows violated or
  // active at the relaxed solution.
  dir_.setZero();
  for (int r = 0; r < num_rows; ++r) {
    const double norm = C.row(r).norm();
    if (!(norm > 0) || !std::isfinite(l[r])) continue;
    const double value = C.row(r).dot(u_relaxed);
    if (value - l[r] <= 1e-9 * (1 + std::abs(l[r]))) dir_ += C.row(r).transpose() / norm;
  }
  const double dn = dir_.norm();
  if (dn > 1e-12 && std::isfinite(dn)) {
    dir_ /= dn;
    AddRay(dir_, u_min, u_max);
  }

  PredictObstacles(obstacles);
  // The incumbent (candidate 0: the previous escape command, else the
  // relaxed solution) is replaced only by a score above its own plus the
  // hysteresis; later challengers must beat the current best strictly.
  int best = 0;
  best_score_ = Evaluate(robot, candidates_.col(0), -kInf, true);
  relaxed_score_ = best_score_;
  if (best_score_ == -kInf && solves_ >= settings_.max_solves) {
    // The budget ran out before the incumbent was scored: nothing to compare, no escape.
    best_ = u_relaxed;
    best_score_ = relaxed_score_ = -kInf;
    return relaxed_index_;
  }
  double bar = best_score_ + settings_.hysteresis;
  num_candidates_ = 1;
  // Without a previous escape, the relaxed command is kept when it is
  // predicted to stay in the safe set (h >= 0 over the horizon).
  const int last = relaxed_index_ == 0 && best_score_ >= 0 ? 1 : num_cand_;
  for (int c = 1; c < last && solves_ < settings_.max_solves; ++c) {
    ++num_candidates_;
    const bool relaxed = c == relaxed_index_;
    const double v = Evaluate(robot, candidates_.col(c), relaxed ? -kInf : bar, true);  // the relaxed one exactly
    if (relaxed) relaxed_score_ = v;
    if (v > bar) {
      best_score_ = bar = v;
      best = c;
    }
  }
  best_ = candidates_.col(best);
  return best;
}

}  // namespace tvcbf
