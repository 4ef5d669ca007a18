#include "tvcbf/barrier/barrier.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace tvcbf {
namespace {

// h at the obstacle position p (orientation of the mean), with inflation s.
ScalingResult At(const Shape& robot, const Pose& X_WR, const Shape& obstacle, const Pose& X_WO,
                 const Eigen::Vector3d& p, double s, const ScalingSettings& settings) {
  return ComputeScaling(robot, X_WR, 1.0, obstacle, Pose(p, X_WO.rotation()), s, settings);
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Sigma symmetric positive semidefinite (to a relative tolerance on the
// pivots of its LDLT) and finite.
bool IsPsd(const Matrix6d& Sigma) {
  if (!Sigma.allFinite()) return false;
  const double scale = Sigma.diagonal().cwiseAbs().maxCoeff();
  if (!(scale > 0)) return Sigma.isZero(0);
  const Eigen::LDLT<Matrix6d> ldlt(Sigma);
  if (ldlt.info() != Eigen::Success) return false;
  return ldlt.vectorD().minCoeff() >= -1e-12 * scale;
}

// -k Sigma g / sqrt(g^T Sigma g) for a Sigma known to be PSD (zero if undefined).
// For a PSD Sigma its position part has |delta_p|^2 <= k^2 lambda_max(Sigma_pp)
// <= k^2 G (G: the Gershgorin bound max_i (Sigma_ii + sum_{j != i} |Sigma_ij|)
// of the position block, which the filter's culling bound uses); IsPsd accepts pivots down to -1e-12 of the
// scale, where that can fail, so the offset is shrunk towards the mean (it
// stays in the ellipsoid) until it holds.
Vector6d OffsetOnEllipsoid(const Matrix6d& Sigma, double k, const Vector6d& g) {
  const Vector6d Sg = Sigma * g;
  const double q = g.dot(Sg);
  if (!(k > 0) || !(q > 0) || !std::isfinite(q)) return Vector6d::Zero();
  Vector6d delta = -(k / std::sqrt(q)) * Sg;
  if (!delta.allFinite()) return Vector6d::Zero();
  const Eigen::Matrix3d P = Sigma.topLeftCorner<3, 3>();
  const double a = std::abs(P(1, 0)), b = std::abs(P(2, 0)), c = std::abs(P(2, 1));
  const double G = std::max({P(0, 0) + a + b, P(1, 1) + a + c, P(2, 2) + b + c, 0.0});
  const double dp = delta.head<3>().norm(), cap = k * std::sqrt(G);
  if (dp > cap) delta *= cap / dp;
  return delta;
}

}  // namespace

Matrix6d PoseCovariance(const ObstacleState& o) {
  Matrix6d S;
  S.topLeftCorner<3, 3>() = 0.5 * (o.Sigma_p + o.Sigma_p.transpose());
  S.bottomRightCorner<3, 3>() = 0.5 * (o.Sigma_theta + o.Sigma_theta.transpose());
  S.topRightCorner<3, 3>() = o.Sigma_ptheta;
  S.bottomLeftCorner<3, 3>() = o.Sigma_ptheta.transpose();
  return S;
}

Matrix6d PrimitivePoseCovariance(const Matrix6d& Sigma_O, const Eigen::Vector3d& r_W) {
  Matrix6d A = Matrix6d::Identity();
  A.topRightCorner<3, 3>() = -Skew(r_W);
  Matrix6d S = A * Sigma_O * A.transpose();
  return 0.5 * (S + S.transpose());
}

Vector6d DangerPoseOffset(const Matrix6d& Sigma, double k, const Vector6d& g) {
  if (!(k > 0) || !std::isfinite(k) || !g.allFinite()) return Vector6d::Zero();
  const Matrix6d S = 0.5 * (Sigma + Sigma.transpose());
  if (!IsPsd(S)) return Vector6d::Zero();
  return OffsetOnEllipsoid(S, k, g);
}

void Validate(const BarrierParams& p, const char* where) {
  TVCBF_THROW_UNLESS(std::isfinite(p.gamma) && p.gamma > 0, std::string(where) + ".gamma", "must be finite and > 0, got " + FormatNumber(p.gamma));
  TVCBF_THROW_UNLESS(std::isfinite(p.beta) && p.beta > 0, std::string(where) + ".beta", "must be finite and > 0, got " + FormatNumber(p.beta));
  TVCBF_THROW_UNLESS(std::isfinite(p.k) && p.k >= 0, std::string(where) + ".k", "must be finite and >= 0, got " + FormatNumber(p.k));
  TVCBF_THROW_UNLESS(std::isfinite(p.b) && p.b >= 0, std::string(where) + ".b", "must be finite and >= 0, got " + FormatNumber(p.b));
  TVCBF_THROW_UNLESS(std::isfinite(p.gamma2) && p.gamma2 >= 0, std::string(where) + ".gamma2", "must be finite and >= 0, got " + FormatNumber(p.gamma2));
}

double ClassK(ClassKMode mode, const BarrierParams& p, double h) {
  if (!(h > 0)) return p.gamma * h;  // also NaN -> NaN
  switch (mode) {
    case ClassKMode::kLinear: break;
    case ClassKMode::kQuadratic: return p.gamma * h + p.gamma2 * h * h;
    case ClassKMode::kLog: return p.gamma * (h + p.beta) * std::log1p(h / p.beta);
  }
  return p.gamma * h;
}

double ClassKSlope(ClassKMode mode, const BarrierParams& p, double h) {
  if (!(h > 0)) return p.gamma;
  switch (mode) {
    case ClassKMode::kLinear: break;
    case ClassKMode::kQuadratic: return p.gamma + 2 * p.gamma2 * h;
    case ClassKMode::kLog: return p.gamma * (1 + std::log1p(h / p.beta));
  }
  return p.gamma;
}

double ClassKMinusLinearMin(ClassKMode mode, const BarrierParams& p, double alpha_lb, double c) {
  // f(alpha) = kappa(alpha - beta) - c alpha is convex (kappa convex), so its
  // minimum over [alpha_lb, inf) is at alpha_lb if f'(alpha_lb) >= 0, else
  // at the stationary point kappa'(alpha - beta) = c (where one exists).
  const double h_lb = alpha_lb - p.beta;
  if (ClassKSlope(mode, p, h_lb) >= c) return ClassK(mode, p, h_lb) - c * alpha_lb;
  double h = 0;
  switch (mode) {
    case ClassKMode::kLinear: return -std::numeric_limits<double>::infinity();
    case ClassKMode::kQuadratic:
      if (!(p.gamma2 > 0)) return -std::numeric_limits<double>::infinity();
      h = (c - p.gamma) / (2 * p.gamma2);
      break;
    case ClassKMode::kLog: h = p.beta * std::expm1(c / p.gamma - 1); break;  // 1 + ln(alpha / beta) = c / gamma
  }
  h = std::max(h, h_lb);  // c > slope(h_lb) >= gamma puts it above 0 and h_lb; guards rounding
  return ClassK(mode, p, h) - c * (h + p.beta);
}

double ApproachSpeed(const Eigen::Vector3d& p_r, const Eigen::Vector3d& v_r, const Eigen::Vector3d& p_o,
                     const Eigen::Vector3d& v_o) {
  const Eigen::Vector3d d = p_r - p_o;
  const double n = d.norm();
  if (!(n > 1e-12)) return 0;
  return (v_o - v_r).dot(d) / n;
}

Eigen::Vector3d DangerPosition(const Eigen::Vector3d& mu, const Eigen::Matrix3d& Sigma, double k,
                               const Eigen::Vector3d& g) {
  const double gn = g.norm();
  if (!(k > 0) || !(gn > 0) || !std::isfinite(gn)) return mu;
  const Eigen::Vector3d d = -g / gn;
  const Eigen::LLT<Eigen::Matrix3d> llt(Sigma);
  if (llt.info() != Eigen::Success) return mu;
  const double q = d.dot(llt.solve(d));
  if (!(q > 0) || !std::isfinite(q)) return mu;
  return mu + (k / std::sqrt(q)) * d;
}

PairBarrier EvaluatePair(const Shape& robot, const PrimitiveState& rs, const Shape& obstacle,
                         const ObstacleState& os, const PairOptions& opt) {
  PairBarrier out;
  const BarrierParams& prm = opt.params;
  const Eigen::Vector3d& mu = os.X_WO.translation();
  out.a_v = ApproachSpeed(rs.X_WR.translation(), rs.v_WR, mu, os.v_WO);
  out.s_a = prm.b > 0 ? std::max(1.0, prm.b * out.a_v) : 1.0;
  if (!std::isfinite(out.s_a)) out.s_a = 1.0;

  // The solve that gives the constraint's gradients and dh/dt: inflated only
  // under kWholeConstraint.
  const double s_lhs = opt.inflation == InflationMode::kWholeConstraint ? out.s_a : 1.0;
  // Shared work within the pair: when psi_D replaces the mean (k > 0), the
  // mean's solve only gives the direction d, which is its normal n_W
  // (= grad_B's position part), so its pose gradients are not formed; the
  // inflated solve below only gives alpha. The results are unchanged.
  ScalingSettings direction_only = opt.scaling;
  direction_only.compute_gradients = false;
  ScalingResult r = At(robot, rs.X_WR, obstacle, os.X_WO, mu, s_lhs, prm.k > 0 ? direction_only : opt.scaling);
  out.p_D = mu;
  // The pose at which h, its gradients and dh/dt are evaluated (psi_D).
  Pose X_WD = os.X_WO;
  if (r.ok() && prm.k > 0 && IsPoseDangerMode(opt.danger)) {
    // psi_D on the 6-D k-ellipsoid: the mean's 6-D gradient (from its normal
    // and witness, FillScalingGradients) gives the linearised minimiser.
    FillScalingGradients(rs.X_WR, os.X_WO, r);
    Matrix6d Sigma = PoseCovariance(os);
    if (!IsPsd(Sigma)) Sigma.setZero();  // no ellipsoid: the mean
    Vector6d delta = OffsetOnEllipsoid(Sigma, prm.k, r.grad_B);
    const bool has_ellipsoid = !delta.isZero(0);
    if (has_ellipsoid) {
      const Pose X_D = os.X_WO.Perturbed(delta);
      const ScalingResult rD = ComputeScaling(robot, rs.X_WR, 1.0, obstacle, X_D, s_lhs, opt.scaling);
      // kPoseExact starts from the better of the linearised pose and the mean
      // (for large rotational uncertainty the first-order pose can raise h).
      const bool worse_than_mean = opt.danger == DangerMode::kPoseExact && rD.ok() && !(rD.alpha < r.alpha);
      if (rD.ok() && !worse_than_mean) {
        r = rD;
        X_WD = X_D;
      } else {
        delta.setZero();
      }
    }
    if (opt.danger == DangerMode::kPoseExact && has_ellipsoid) {
      // Minimise h over the ellipsoid in the offset coordinates delta (X =
      // X_WO.Perturbed(delta)): move towards the linearised minimiser at the
      // current pose with backtracking, accepting only decreases of h. The
      // targets lie on the ellipsoid and the start in it, so every iterate (a
      // convex combination) stays in it. The search direction uses the
      // world-frame gradient at the current pose (the offset's rotation
      // Jacobian J_l(delta_theta) ~ I is not applied; it only steers the search).
      for (int it = 0; it < opt.exact_iterations; ++it) {
        const Vector6d target = OffsetOnEllipsoid(Sigma, prm.k, r.grad_B);
        if (target.isZero(0)) break;
        bool improved = false;
        for (double t = 1.0; t > 1.0 / 64; t *= 0.5) {
          const Vector6d d = delta + t * (target - delta);
          const Pose X = os.X_WO.Perturbed(d);
          const ScalingResult rt = ComputeScaling(robot, rs.X_WR, 1.0, obstacle, X, s_lhs, opt.scaling);
          if (rt.ok() && rt.alpha < r.alpha - 1e-12 * std::max(1.0, r.alpha)) {
            r = rt;
            delta = d;
            X_WD = X;
            improved = true;
            break;
          }
        }
        if (!improved) break;
      }
    }
    out.p_D = X_WD.translation();
    out.dtheta_D = delta.tail<3>();
  } else if (r.ok() && prm.k > 0) {
    const Eigen::Vector3d pD = DangerPosition(mu, os.Sigma_p, prm.k, r.n_W);
    ScalingResult rD = At(robot, rs.X_WR, obstacle, os.X_WO, pD, s_lhs, opt.scaling);
    if (rD.ok()) {
      out.p_D = pD;
      r = rD;
    } else if (r.ok()) {
      FillScalingGradients(rs.X_WR, Pose(mu, os.X_WO.rotation()), r);  // the mean's gradients after all
    }
    if (opt.danger == DangerMode::kExact && out.p_D != mu) {
      // Minimise h over {p : (p - mu)^T Sigma^-1 (p - mu) <= k^2}: the linear
      // model's minimiser on the ellipsoid is mu - k Sigma g / sqrt(g^T Sigma g);
      // move towards it with backtracking, accepting only decreases of h (so
      // the result is never worse than the paper's construction).
      for (int it = 0; it < opt.exact_iterations; ++it) {
        const Eigen::Vector3d g = r.grad_B.head<3>();
        const Eigen::Vector3d Sg = os.Sigma_p * g;
        const double q = g.dot(Sg);
        if (!(q > 0)) break;
        const Eigen::Vector3d target = mu - (prm.k / std::sqrt(q)) * Sg;
        bool improved = false;
        for (double t = 1.0; t > 1.0 / 64; t *= 0.5) {
          const Eigen::Vector3d p = out.p_D + t * (target - out.p_D);
          const ScalingResult rt = At(robot, rs.X_WR, obstacle, os.X_WO, p, s_lhs, opt.scaling);
          if (rt.ok() && rt.alpha < r.alpha - 1e-12 * std::max(1.0, r.alpha)) {
            r = rt;
            out.p_D = p;
            improved = true;
            break;
          }
        }
        if (!improved) break;
      }
    }
  }
  // The inflated barrier for the -gamma h term.
  double alpha = r.alpha;
  bool ok = r.ok();
  if (ok && s_lhs != out.s_a) {
    const ScalingResult ri = ComputeScaling(robot, rs.X_WR, 1.0, obstacle, Pose(out.p_D, X_WD.rotation()), out.s_a,
                                            direction_only);
    ok = ri.ok();
    alpha = ri.alpha;
  }
  if (!ok) {
    out.status = PairStatus::kScalingFailed;
    out.alpha = out.alpha_lhs = 0;
    out.h = -prm.beta;
    return out;
  }
  out.status = PairStatus::kOk;
  out.alpha = alpha;
  out.alpha_lhs = r.alpha;
  out.h = alpha - prm.beta;
  out.grad_robot = r.grad_A;
  out.grad_obstacle = r.grad_B;
  switch (opt.dhdt) {
    case DhDtMode::kStatic: out.dhdt = 0; break;
    case DhDtMode::kFiniteDifference:
      if (os.fd_dt > 0 && std::isfinite(os.fd_dt)) {
        // The same danger offset applied to the predicted mean.
        const Eigen::Vector3d p_next = os.X_WO_next.translation() + (out.p_D - mu);
        const Eigen::Matrix3d R_next = IsPoseDangerMode(opt.danger)
                                           ? Eigen::Matrix3d(ExpSO3(out.dtheta_D) * os.X_WO_next.rotation())
                                           : os.X_WO_next.rotation();
        const ScalingResult rn = ComputeScaling(robot, rs.X_WR, 1.0, obstacle, Pose(p_next, R_next), s_lhs, opt.scaling);
        if (rn.ok()) {
          out.dhdt = (rn.alpha - r.alpha) / os.fd_dt;
          break;
        }
      }
      [[fallthrough]];
    case DhDtMode::kAnalytic: {
      // psi_D = (mu + delta_p, Exp(dtheta_D) R) with the offset held fixed
      // turns at Exp(dtheta_D) w (as the finite difference above sees it).
      const Eigen::Vector3d w_D =
          IsPoseDangerMode(opt.danger) ? Eigen::Vector3d(ExpSO3(out.dtheta_D) * os.w_WO) : os.w_WO;
      double rot = r.grad_B.tail<3>().dot(w_D);
      // kClearance: the rotation's effect on the unscaled obstacle (barrier.h).
      if (opt.dhdt == DhDtMode::kAnalytic && opt.rotation == RotationMode::kClearance && r.alpha > prm.beta) rot *= prm.beta / r.alpha;
      out.dhdt = r.grad_B.head<3>().dot(os.v_WO) + rot;
      break;
    }
  }
  return out;
}

}  // namespace tvcbf
