#include "tvcbf/baselines/mpc.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <sstream>
#include <stdexcept>
#include <string>

#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

namespace tvcbf::baselines {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Knot counts above this are rejected (the dense QP would not fit anyway).
constexpr double kMaxKnots = 10000;

// Validates the constructor's arguments before any member is built from them.
const MpcSettings& CheckArguments(const MpcSettings& settings, double robot_radius, int num_obstacles,
                                  const Eigen::Vector2d& u_min, const Eigen::Vector2d& u_max) {
  Validate(settings, "mpc");
  TVCBF_THROW_UNLESS(std::isfinite(robot_radius) && robot_radius > 0, "PlanarMpc.robot_radius",
                     "must be finite and > 0, got " + FormatNumber(robot_radius));
  TVCBF_THROW_UNLESS(num_obstacles >= 0, "PlanarMpc.num_obstacles", "must be >= 0, got " + FormatNumber(num_obstacles));
  for (int a = 0; a < 2; ++a) {
    if (std::isfinite(u_min[a]) && std::isfinite(u_max[a]) && u_min[a] <= u_max[a]) continue;
    ThrowInputError("PlanarMpc.u_min[" + std::to_string(a) + "]", "must be finite and <= u_max[" + std::to_string(a) +
                    "] (finite), got u_min = " + FormatNumber(u_min[a]) + ", u_max = " + FormatNumber(u_max[a]));
  }
  return settings;
}

int KnotCount(const MpcSettings& s) { return static_cast<int>(std::lround(s.horizon / s.step)); }

// Signed distance between the robot's sphere at pbar and the obstacle's sphere
// at o (both in the plane z = 0). FCL 0.7 reports -1 for overlapping (and
// touching) spheres instead of the penetration depth, so there the value is
// computed from the centres, |pbar - o| - (r_robot + r_obs), which is also
// what FCL returns for separated spheres.
double SphereSignedDistance(const fcl::Sphered& robot, const Eigen::Vector2d& pbar, const fcl::Sphered& obstacle,
                            const Eigen::Vector2d& o) {
  fcl::Transform3d X_robot = fcl::Transform3d::Identity();
  fcl::Transform3d X_obstacle = fcl::Transform3d::Identity();
  X_robot.translation() << pbar.x(), pbar.y(), 0.0;
  X_obstacle.translation() << o.x(), o.y(), 0.0;
  const fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&robot, X_robot, &obstacle, X_obstacle, request, result);
  const double d = result.min_distance;
  if (std::isfinite(d) && d > 0) return d;
  return (pbar - o).norm() - (robot.radius + obstacle.radius);
}

}  // namespace

std::string_view MpcStatusName(MpcStatus status) { return EnumName(status); }

void Validate(const MpcSettings& s, const char* where) {
  const auto positive = [&](const char* field, double v) {
    TVCBF_THROW_UNLESS(std::isfinite(v) && v > 0, std::string(where) + "." + field, "must be finite and > 0, got " + FormatNumber(v));
  };
  positive("horizon", s.horizon);
  positive("step", s.step);
  TVCBF_THROW_UNLESS(s.step <= s.horizon, std::string(where) + ".step", "must be <= horizon, got " + FormatNumber(s.step));
  TVCBF_THROW_UNLESS(s.horizon / s.step <= kMaxKnots, std::string(where) + ".horizon",
                     "must be <= 10000 steps, got " + FormatNumber(s.horizon));
  for (const auto& [field, v] : {std::pair<const char*, double>{"d_risk", s.d_risk}, {"d_obs", s.d_obs},
                                 {"w_target", s.w_target}, {"w_effort", s.w_effort}, {"w_avoid", s.w_avoid}}) {
    positive(field, v);
  }
}

PlanarMpc::PlanarMpc(const MpcSettings& settings, double robot_radius, int num_obstacles,
                     const Eigen::Vector2d& u_min, const Eigen::Vector2d& u_max)
    : settings_(CheckArguments(settings, robot_radius, num_obstacles, u_min, u_max)),
      N_(KnotCount(settings_)),
      plan_p_(Eigen::Matrix2Xd::Zero(2, N_)),
      M_(num_obstacles),
      robot_radius_(robot_radius),
      u_min_(u_min),
      u_max_(u_max),
      fallback_(Eigen::Vector2d::Zero().cwiseMax(u_min).cwiseMin(u_max)),
      lin_p_(Eigen::Matrix2Xd::Zero(2, N_)),
      qp_(2 * N_ + N_ * num_obstacles, N_ * num_obstacles, settings_.qp) {
  const int N = N_, M = M_, R = N * M, n = 2 * N + R;
  const double dt = settings_.step;
  const double wt = settings_.w_target, we = settings_.w_effort, wa = settings_.w_avoid;
  gain_.resize(N);
  for (int i = 0; i < N; ++i) gain_[i] = N - i;
  // Cost sum_{k=1..N} wt |p_k - goal|^2 + we |u|^2 + wa |s|^2 with
  // p_k = p_0 + dt sum_{i<k} u_i, written as 1/2 z^T H z + g^T z (+ const):
  // d^2/du_i,a du_j,a = 2 (wt dt^2 #{k : k > max(i, j)} + we [i = j]).
  H_ = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      const double v = 2.0 * (wt * dt * dt * (N - std::max(i, j)) + (i == j ? we : 0.0));
      H_(2 * i, 2 * j) = v;
      H_(2 * i + 1, 2 * j + 1) = v;
    }
  }
  for (int r = 0; r < R; ++r) H_(2 * N + r, 2 * N + r) = 2.0 * wa;
  g_ = Eigen::VectorXd::Zero(n);
  lb_.resize(n);
  ub_.resize(n);
  for (int i = 0; i < N; ++i) {
    lb_.segment<2>(2 * i) = u_min_;
    ub_.segment<2>(2 * i) = u_max_;
  }
  lb_.tail(R).setZero();
  ub_.tail(R).setConstant(kInf);
  C_ = Eigen::MatrixXd::Zero(R, n);
  for (int r = 0; r < R; ++r) C_(r, 2 * N + r) = 1.0;
  l_ = Eigen::VectorXd::Constant(R, -kInf);
  u_ = Eigen::VectorXd::Constant(R, kInf);
  out_.min_signed_distance = kInf;
}

void PlanarMpc::Reset() {
  has_plan_ = false;
  plan_p_.setZero();
  qp_.ResetWarmStart();
}

void PlanarMpc::Fallback(MpcStatus status, const Eigen::Vector2d& p0, bool store_plan) {
  out_.status = status;
  out_.u = fallback_;
  out_.max_slack = 0;
  if (store_plan) {
    for (int k = 1; k <= N_; ++k) plan_p_.col(k - 1) = p0 + (k * settings_.step) * fallback_;
    has_plan_ = true;
  }
}

const MpcOutput& PlanarMpc::Step(const Eigen::Vector3d& p_robot, const Eigen::Vector3d& goal,
                                 const std::vector<MpcObstacle>& obstacles) {
  out_.qp_status = QpStatus::kInvalidInput;
  out_.num_avoidance_rows = 0;
  out_.min_signed_distance = kInf;
  out_.max_slack = 0;
  out_.qp_iterations = 0;
  bool valid = p_robot.allFinite() && goal.allFinite() && static_cast<int>(obstacles.size()) == M_;
  for (int j = 0; valid && j < M_; ++j) valid = obstacles[j].p.allFinite() && obstacles[j].v.allFinite();
  if (!valid) {
    Fallback(MpcStatus::kInvalidInput, Eigen::Vector2d::Zero(), false);
    return out_;
  }

  const int N = N_, M = M_;
  const double dt = settings_.step;
  const Eigen::Vector2d p0 = p_robot.head<2>();
  const Eigen::Vector2d target = goal.head<2>();

  // Linearisation points: the previous plan shifted by one knot, its last
  // knot repeated; without a plan, the current position at every knot.
  if (has_plan_) {
    lin_p_.leftCols(N - 1) = plan_p_.rightCols(N - 1);
    lin_p_.col(N - 1) = plan_p_.col(N - 1);
  } else {
    lin_p_.colwise() = p0;
  }

  // Gradient: d/du_i,a of sum_k wt |p_k - goal|^2 at u = 0 is
  // 2 wt dt (N - i) (p0 - goal)_a.
  const double gscale = 2.0 * settings_.w_target * dt;
  for (int i = 0; i < N; ++i) g_.segment<2>(2 * i) = (gscale * gain_[i]) * (p0 - target);

  // Half-space rows n^T (p_k - o_k) + s_kj >= r_robot + d_obs, i.e.
  // dt n^T sum_{i<k} u_i + s_kj >= r_robot + d_obs + n^T (o_k - p0).
  const fcl::Sphered robot_sphere(robot_radius_);
  const fcl::Sphered obstacle_sphere(settings_.d_obs);
  const double clearance = robot_radius_ + settings_.d_obs;
  double min_sd = kInf;
  int rows = 0;
  for (int k = 1; k <= N; ++k) {
    const Eigen::Vector2d pbar = lin_p_.col(k - 1);
    for (int j = 0; j < M; ++j) {
      const int r = (k - 1) * M + j;
      const Eigen::Vector2d o = obstacles[j].p.head<2>() + (k * dt) * obstacles[j].v.head<2>();
      const double sd = SphereSignedDistance(robot_sphere, pbar, obstacle_sphere, o);
      min_sd = std::min(min_sd, sd);
      Eigen::Vector2d nrm = pbar - o;
      double len = nrm.norm();
      if (!(len > 1e-12 * (1.0 + o.norm()))) {
        nrm = p0 - o;  // centres coincide: push towards the robot's current position
        len = nrm.norm();
        if (!(len > 1e-12 * (1.0 + o.norm()))) {
          nrm = Eigen::Vector2d(0.0, 1.0);
          len = 1.0;
        }
      }
      nrm /= len;
      for (int i = 0; i < k; ++i) {
        C_(r, 2 * i) = dt * nrm.x();
        C_(r, 2 * i + 1) = dt * nrm.y();
      }
      if (sd < settings_.d_risk) {
        l_[r] = clearance + nrm.dot(o - p0);
        ++rows;
      } else {
        l_[r] = -kInf;
      }
    }
  }
  out_.num_avoidance_rows = rows;
  out_.min_signed_distance = min_sd;

  const QpStatus st = qp_.Solve(H_, g_, lb_, ub_, C_, l_, u_);
  const QpResult& res = qp_.result();
  out_.qp_status = st;
  out_.qp_iterations = res.iterations;
  if (st != QpStatus::kSolved || !res.x.allFinite()) {
    Fallback(MpcStatus::kFallback, p0, true);
    return out_;
  }
  out_.status = MpcStatus::kOk;
  out_.u = res.x.head<2>().cwiseMax(u_min_).cwiseMin(u_max_);
  out_.max_slack = M > 0 ? std::max(0.0, res.x.tail(N * M).maxCoeff()) : 0.0;
  Eigen::Vector2d p = p0;
  for (int k = 1; k <= N; ++k) {
    p += dt * res.x.segment<2>(2 * (k - 1));
    plan_p_.col(k - 1) = p;
  }
  has_plan_ = true;
  return out_;
}

}  // namespace tvcbf::baselines
