#include "tvcbf/qp/dense_qp.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
// H must be symmetric to this fraction of its largest entry.
constexpr double kSymmetryTolerance = 1e-10;

// x * 0 is 0 for finite x and NaN otherwise; one vectorised reduction.
template <typename Derived>
bool AllFinite(const Eigen::DenseBase<Derived>& a) {
  return (a.derived().array() * 0.0).sum() == 0.0;
}

// Validity of one pair of bounds lo <= . <= hi: no NaN, lo < +inf, hi > -inf, lo <= hi.
bool ValidBounds(double lo, double hi) {
  return !std::isnan(lo) && !std::isnan(hi) && lo < kInf && hi > -kInf && lo <= hi;
}

}  // namespace

std::string_view QpStatusName(QpStatus status) { return EnumName(status); }

// The arguments of one Solve(). Constraint ids: 0..n-1 are the bounds on x_j,
// n..n+m-1 the rows of C. An oriented constraint (id, side) reads
// side * c^T x >= Rhs(id, side): side +1 is the lower side, -1 the upper.
struct DenseQp::Problem {
  const Eigen::Ref<const Eigen::MatrixXd>& H;
  const Eigen::Ref<const Eigen::VectorXd>& g;
  const Eigen::Ref<const Eigen::VectorXd>& lb;
  const Eigen::Ref<const Eigen::VectorXd>& ub;
  const Eigen::Ref<const Eigen::MatrixXd>& C;
  const Eigen::Ref<const Eigen::VectorXd>& l;
  const Eigen::Ref<const Eigen::VectorXd>& u;
  int n;

  double Lo(int id) const { return id < n ? lb[id] : l[id - n]; }
  double Hi(int id) const { return id < n ? ub[id] : u[id - n]; }
  bool IsEquality(int id) const { return Lo(id) == Hi(id); }
  double Rhs(int id, int side) const { return side > 0 ? Lo(id) : -Hi(id); }
  // side * c^T x - Rhs: >= 0 when the oriented constraint holds.
  double Slack(int id, int side, const Eigen::VectorXd& x) const {
    const double cx = id < n ? x[id] : C.row(id - n).dot(x);
    return side * cx - Rhs(id, side);
  }
};

DenseQp::DenseQp(int n, int m, const QpSettings& settings)
    : n_(n), m_(m), mc_(std::max(m, 0)), settings_(settings), llt_(std::max(n, 0)) {
  if (n < 1) ThrowInputError("DenseQp.n", "must be >= 1, got " + std::to_string(n));
  if (m < 0) ThrowInputError("DenseQp.m", "must be >= 0, got " + std::to_string(m));
  if (!std::isfinite(settings.tolerance) || !(settings.tolerance > 0)) {
    ThrowInputError("QpSettings.tolerance", "must be finite and > 0, got " + FormatNumber(settings.tolerance));
  }
  if (settings.max_iterations < 0) {
    ThrowInputError("QpSettings.max_iterations", "must be >= 0 (0: automatic), got " + FormatNumber(settings.max_iterations));
  }
  if (!(settings.dependence_tolerance > 0 && settings.dependence_tolerance < 1)) {
    ThrowInputError("QpSettings.dependence_tolerance", "must be in (0, 1), got " + FormatNumber(settings.dependence_tolerance));
  }
  max_iterations_ = settings.max_iterations > 0 ? settings.max_iterations : 5 * (n + m) + 100;
  result_.x = Eigen::VectorXd::Zero(n);
  result_.z_bounds = Eigen::VectorXd::Zero(n);
  result_.z_constraints = Eigen::VectorXd::Zero(m);
  result_.objective = kInf;
  J_ = Eigen::MatrixXd::Zero(n, n);
  R_ = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::VectorXd* v : {&x_, &d_, &z_, &r_, &u_, &w_, &v_, &h_}) *v = Eigen::VectorXd::Zero(n);
  cx_ = Eigen::VectorXd::Zero(m);
  row_norm_ = Eigen::VectorXd::Zero(m);
  active_id_.assign(n, -1);
  active_side_.assign(n, 0);
  prev_id_.assign(n, -1);
  prev_side_.assign(n, 0);
  in_set_.assign(n + m, 0);
}

void DenseQp::set_num_rows(int m) { mc_ = std::min(std::max(m, 0), m_); }

QpStatus DenseQp::Solve(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                        const Eigen::Ref<const Eigen::VectorXd>& lb, const Eigen::Ref<const Eigen::VectorXd>& ub,
                        const Eigen::Ref<const Eigen::MatrixXd>& C, const Eigen::Ref<const Eigen::VectorXd>& l,
                        const Eigen::Ref<const Eigen::VectorXd>& u) {
  const int n = n_, m = mc_;
  result_.iterations = 0;
  result_.num_active = 0;
  result_.num_warm_start = 0;
  iterations_ = 0;
  num_warm_ = 0;
  // --- validation: nothing below reads an argument before it is checked.
  bool valid = H.rows() == n && H.cols() == n && g.size() == n && lb.size() == n && ub.size() == n &&
               C.rows() == m && (C.cols() == n || m == 0) && l.size() == m && u.size() == m;
  valid = valid && AllFinite(H) && AllFinite(g) && (m == 0 || AllFinite(C));
  for (int j = 0; valid && j < n; ++j) valid = ValidBounds(lb[j], ub[j]);
  for (int i = 0; valid && i < m; ++i) valid = ValidBounds(l[i], u[i]);
  if (valid) {
    const double sym_tol = kSymmetryTolerance * H.cwiseAbs().maxCoeff();
    for (int j = 1; valid && j < n; ++j) {
      for (int i = 0; i < j; ++i) {
        if (std::abs(H(i, j) - H(j, i)) > sym_tol) {
          valid = false;
          break;
        }
      }
    }
  }
  if (!valid) {
    // x keeps the previous solve's value (finite: zeros before the first).
    result_.status = QpStatus::kInvalidInput;
    result_.z_bounds.setZero();
    result_.z_constraints.setZero();
    result_.objective = kInf;
    return result_.status;
  }
  const Problem p{H, g, lb, ub, C, l, u, n};
  const QpStatus status = Factorize(p) ? Run(p) : QpStatus::kNonConvex;
  Finish(p, status);
  return status;
}

// H = L L^T (lower triangle of H). J = L^-T (J J^T = H^-1) is formed only
// when the first constraint enters the working set (EnsureJ).
bool DenseQp::Factorize(const Problem& p) {
  const int n = n_;
  j_ready_ = false;
  double max_diag = 0;
  for (int j = 0; j < n; ++j) max_diag = std::max(max_diag, p.H(j, j));
  if (!(max_diag > 0)) return false;
  llt_.compute(p.H);
  if (llt_.info() != Eigen::Success) return false;
  // Pivots below this are numerically zero: not positive definite.
  const double pivot_floor = n * kEps * max_diag;
  const auto& L = llt_.matrixLLT();
  for (int j = 0; j < n; ++j) {
    if (!(L(j, j) * L(j, j) > pivot_floor)) return false;
  }
  return true;
}

// J = L^-T = U^-1 with U = L^T, column by column: J(0:j, j) = -J(0:j, 0:j) U(0:j, j) / U(j, j).
void DenseQp::EnsureJ() {
  if (j_ready_) return;
  const int n = n_;
  const auto& L = llt_.matrixLLT();
  for (int j = 0; j < n; ++j) {
    const double inv = 1.0 / L(j, j);
    if (j > 0) {
      h_.head(j) = L.row(j).head(j).transpose();
      J_.col(j).head(j).noalias() = J_.topLeftCorner(j, j).triangularView<Eigen::Upper>() * h_.head(j);
      J_.col(j).head(j) *= -inv;
    }
    J_(j, j) = inv;
    J_.col(j).tail(n - 1 - j).setZero();
  }
  j_ready_ = true;
}

// d = J^T n for the oriented normal n of (id, side).
void DenseQp::ComputeD(const Problem& p, int id, int side) {
  EnsureJ();
  if (id < n_) {
    d_ = J_.row(id).transpose();
  } else {
    h_ = p.C.row(id - n_).transpose();
    d_.noalias() = J_.transpose() * h_;
  }
  if (side < 0) d_ = -d_;
}

// Appends (id, side) to the working set; d_ must hold J^T n for it, with a
// nonzero part d_(q..n-1). One Householder reflection of J's last n - q
// columns maps that part onto a multiple of e_q.
void DenseQp::AddToWorkingSet(int id, int side, double multiplier) {
  const int q = q_, nq = n_ - q;
  auto d2 = d_.segment(q, nq);
  double sigma = d2(0);
  if (nq > 1) {
    const double alpha = d2.norm();
    sigma = d2(0) >= 0 ? -alpha : alpha;
    auto v = v_.head(nq);
    v = d2;
    v(0) -= sigma;
    const double vtv = v.squaredNorm();
    if (vtv > 0) {
      auto J2 = J_.rightCols(nq);
      w_.noalias() = J2 * v;
      w_ *= 2.0 / vtv;
      J2.noalias() -= w_ * v.transpose();
    }
  }
  if (sigma < 0) {
    J_.col(q) = -J_.col(q);
    sigma = -sigma;
  }
  R_.col(q).head(q) = d_.head(q);
  R_(q, q) = sigma;
  active_id_[q] = id;
  active_side_[q] = side;
  u_[q] = multiplier;
  in_set_[id] = 1;
  ++q_;
  ignore_id_ = -1;
}

// Removes working-set entry k: deletes column k of R and restores the
// triangle with Givens rotations on rows k..q-1, applied to J's columns too.
void DenseQp::DropFromWorkingSet(int k) {
  const int q = q_;
  in_set_[active_id_[k]] = 0;
  for (int j = k; j < q - 1; ++j) {
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
    active_id_[j] = active_id_[j + 1];
    active_side_[j] = active_side_[j + 1];
    u_[j] = u_[j + 1];
  }
  for (int j = k; j < q - 1; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    const double rr = std::hypot(a, b);
    const double c = a / rr, s = b / rr;
    R_(j, j) = rr;
    R_(j + 1, j) = 0;
    for (int col = j + 1; col < q - 1; ++col) {
      const double r0 = R_(j, col), r1 = R_(j + 1, col);
      R_(j, col) = c * r0 + s * r1;
      R_(j + 1, col) = -s * r0 + c * r1;
    }
    double* J0 = J_.col(j).data();
    double* J1 = J_.col(j + 1).data();
    for (int i = 0; i < n_; ++i) {
      const double a0 = J0[i], a1 = J1[i];
      J0[i] = c * a0 + s * a1;
      J1[i] = -s * a0 + c * a1;
    }
  }
  --q_;
  ignore_id_ = -1;
}

// x and u from scratch for the working set held as equalities:
//   w = R^-T b_A,  x = J1 w - J2 J2^T g,  u = R^-1 (w + J1^T g).
// Returns false on a non-finite result.
bool DenseQp::Recompute(const Problem& p) {
  const int q = q_, nq = n_ - q_;
  for (int k = 0; k < q; ++k) w_[k] = p.Rhs(active_id_[k], active_side_[k]);
  if (!j_ready_) {
    // Empty working set, J not formed yet: x = -H^-1 g.
    x_ = -p.g;
    llt_.solveInPlace(x_);
    return x_.allFinite();
  }
  auto Rq = R_.topLeftCorner(q, q).triangularView<Eigen::Upper>();
  if (q > 0) {
    Rq.transpose().solveInPlace(w_.head(q));
    x_.noalias() = J_.leftCols(q) * w_.head(q);
  } else {
    x_.setZero();
  }
  if (nq > 0) {
    v_.head(nq).noalias() = J_.rightCols(nq).transpose() * p.g;
    x_.noalias() -= J_.rightCols(nq) * v_.head(nq);
  }
  if (q > 0) {
    u_.head(q) = w_.head(q);
    u_.head(q).noalias() += J_.leftCols(q).transpose() * p.g;
    Rq.solveInPlace(u_.head(q));
  }
  return x_.allFinite() && u_.head(q).allFinite();
}

// Recompute(), then drop the most negative inequality multiplier and repeat
// until all are >= 0 (to tolerance). This turns any working set into a valid
// dual-feasible start (used for the warm start and after the main loop).
bool DenseQp::RecomputeDualFeasible(const Problem& p, bool& hit_limit) {
  hit_limit = false;
  for (;;) {
    if (!Recompute(p)) return false;
    const double umax = q_ > 0 ? u_.head(q_).cwiseAbs().maxCoeff() : 0.0;
    double worst = -settings_.tolerance * (1 + umax);
    int k = -1;
    for (int j = 0; j < q_; ++j) {
      if (u_[j] < worst && !p.IsEquality(active_id_[j])) {
        worst = u_[j];
        k = j;
      }
    }
    if (k < 0) return true;
    if (iterations_ >= max_iterations_) {
      hit_limit = true;
      return false;
    }
    DropFromWorkingSet(k);
    ++iterations_;
  }
}

// The most violated constraint outside the working set (violation measured in
// distance to its hyperplane), if any violates the tolerance.
bool DenseQp::SelectViolated(const Problem& p, int& id, int& side, double& slack) {
  const double tol = settings_.tolerance;
  double best = 0;
  id = -1;
  for (int j = 0; j < n_; ++j) {
    if (in_set_[j] || j == ignore_id_) continue;
    const double xj = x_[j], lo = p.lb[j], hi = p.ub[j];
    if (lo > -kInf) {
      const double v = lo - xj;
      if (v > tol * (1 + std::abs(lo)) && v > best) best = v, id = j, side = 1, slack = -v;
    }
    if (hi < kInf) {
      const double v = xj - hi;
      if (v > tol * (1 + std::abs(hi)) && v > best) best = v, id = j, side = -1, slack = -v;
    }
  }
  if (mc_ > 0) {
    cx_.head(mc_).noalias() = p.C * x_;
    for (int i = 0; i < mc_; ++i) {
      const double norm = row_norm_[i];
      if (in_set_[n_ + i] || norm == 0 || n_ + i == ignore_id_) continue;
      const double lo = p.l[i], hi = p.u[i];
      if (lo > -kInf) {
        const double v = lo - cx_[i];
        if (v > tol * (norm + std::abs(lo)) && v / norm > best) best = v / norm, id = n_ + i, side = 1, slack = -v;
      }
      if (hi < kInf) {
        const double v = cx_[i] - hi;
        if (v > tol * (norm + std::abs(hi)) && v / norm > best) best = v / norm, id = n_ + i, side = -1, slack = -v;
      }
    }
  }
  return id >= 0;
}

QpStatus DenseQp::Run(const Problem& p) {
  const int n = n_, m = mc_, max_it = max_iterations_;
  q_ = 0;
  ignore_id_ = -1;
  std::fill(in_set_.begin(), in_set_.end(), 0);
  if (m > 0) row_norm_.head(m).noalias() = p.C.rowwise().norm();
  // A zero row constrains nothing, or is infeasible on its own.
  for (int i = 0; i < m; ++i) {
    if (row_norm_[i] != 0) continue;
    const double tol = settings_.tolerance;
    if (p.l[i] > tol || p.u[i] < -tol) {
      cert_id_ = n + i;
      cert_side_ = p.l[i] > tol ? 1 : -1;
      Recompute(p);
      return QpStatus::kPrimalInfeasible;
    }
  }
  // Warm start: re-add the previous active set, skipping constraints that no
  // longer exist (infinite side) or have become linearly dependent.
  if (settings_.warm_start) {
    for (int k = 0; k < prev_q_; ++k) {
      const int id = prev_id_[k], side = prev_side_[k];
      if (id >= n + m) continue;  // a row beyond this solve's num_rows()
      if ((side > 0 ? p.Lo(id) : p.Hi(id)) == (side > 0 ? -kInf : kInf)) continue;
      if (id >= n && row_norm_[id - n] == 0) continue;
      ComputeD(p, id, side);
      const int nq = n - q_;
      if (nq == 0 || !(d_.tail(nq).norm() > settings_.dependence_tolerance * d_.norm())) continue;
      AddToWorkingSet(id, side, 0.0);
      ++num_warm_;
    }
  }
  bool hit_limit = false;
  if (!RecomputeDualFeasible(p, hit_limit)) return hit_limit ? QpStatus::kMaxIterations : QpStatus::kNumericalError;
  bool fresh = true;  // x_, u_ recomputed from the working set, nothing changed since
  for (;;) {
    int id = -1, side = 0;
    double s = 0;
    if (!SelectViolated(p, id, side, s)) {
      if (fresh) return QpStatus::kSolved;
      // Candidate optimum: refresh x and u from the factorisation (removes
      // accumulated rounding) and check again.
      if (!RecomputeDualFeasible(p, hit_limit)) return hit_limit ? QpStatus::kMaxIterations : QpStatus::kNumericalError;
      fresh = true;
      continue;
    }
    fresh = false;
    if (iterations_ >= max_it) return QpStatus::kMaxIterations;
    // Make (id, side) active: dual ascent until it is satisfied with
    // equality, dropping constraints whose multiplier reaches zero on the way.
    double u_new = 0;
    for (;;) {
      ComputeD(p, id, side);
      const int q = q_, nq = n - q;
      const double d2_norm = nq > 0 ? d_.tail(nq).norm() : 0.0;
      const bool dependent = !(d2_norm > settings_.dependence_tolerance * d_.norm());
      // Dual direction r = R^-1 d1: the working-set multipliers fall by t r.
      if (q > 0) {
        r_.head(q) = d_.head(q);
        R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
      }
      int k = -1;
      double t1 = kInf;
      for (int j = 0; j < q; ++j) {
        if (r_[j] > 0 && !p.IsEquality(active_id_[j])) {
          const double t = std::max(u_[j], 0.0) / r_[j];
          if (t < t1) t1 = t, k = j;
        }
      }
      if (dependent) {
        if (k < 0) {
          // n = N r with r <= 0 on the inequalities. On the working set's
          // manifold N^T x = b_A the slack of (id, side) is then the constant
          // r^T b_A - b. Violated: infeasible, and (r, 1) is a Farkas
          // certificate. Not violated: the selection was due to rounding
          // drift in x; refresh x from the factorisation and carry on.
          double s_exact = -p.Rhs(id, side);
          for (int j = 0; j < q; ++j) s_exact += r_[j] * p.Rhs(active_id_[j], active_side_[j]);
          const double norm = id < n ? 1.0 : row_norm_[id - n];
          if (-s_exact > settings_.tolerance * (norm + std::abs(p.Rhs(id, side)))) {
            cert_id_ = id;
            cert_side_ = side;
            return QpStatus::kPrimalInfeasible;
          }
          if (iterations_ >= max_it) return QpStatus::kMaxIterations;
          ++iterations_;
          const int q_before = q_;
          if (!RecomputeDualFeasible(p, hit_limit)) {
            return hit_limit ? QpStatus::kMaxIterations : QpStatus::kNumericalError;
          }
          fresh = true;
          // Skip it until the working set changes (unless the refresh did).
          if (q_ == q_before) ignore_id_ = id;
          break;
        }
        u_.head(q) -= t1 * r_.head(q);
        u_new += t1;
        DropFromWorkingSet(k);
        ++iterations_;
        if (iterations_ >= max_it) return QpStatus::kMaxIterations;
        continue;
      }
      z_.noalias() = J_.rightCols(nq) * d_.tail(nq);  // primal direction
      const double zn = d2_norm * d2_norm;              // = z^T n
      const double t2 = std::max(-s, 0.0) / zn;
      if (t2 <= t1) {
        x_ += t2 * z_;
        u_.head(q) -= t2 * r_.head(q);
        AddToWorkingSet(id, side, u_new + t2);
        ++iterations_;
        break;
      }
      x_ += t1 * z_;
      u_.head(q) -= t1 * r_.head(q);
      u_new += t1;
      DropFromWorkingSet(k);
      ++iterations_;
      if (iterations_ >= max_it) return QpStatus::kMaxIterations;
      s = p.Slack(id, side, x_);
    }
  }
}

void DenseQp::Finish(const Problem& p, QpStatus status) {
  const int n = n_;
  result_.status = status;
  result_.iterations = iterations_;
  result_.num_warm_start = num_warm_;
  result_.z_bounds.setZero();
  result_.z_constraints.setZero();
  auto set_z = [&](int id, double z) {
    if (id < n) {
      result_.z_bounds[id] = z;
    } else {
      result_.z_constraints[id - n] = z;
    }
  };
  if (status == QpStatus::kSolved) {
    result_.x = x_;
    result_.num_active = q_;
    for (int k = 0; k < q_; ++k) {
      const int id = active_id_[k];
      const double uk = p.IsEquality(id) ? u_[k] : std::max(u_[k], 0.0);
      set_z(id, -active_side_[k] * uk);
      prev_id_[k] = id;
      prev_side_[k] = active_side_[k];
    }
    prev_q_ = q_;
  } else {
    // The last iterate (for kNonConvex, or a non-finite iterate, the previous
    // solution), projected onto the box lb <= x <= ub.
    if (status != QpStatus::kNonConvex && x_.allFinite()) result_.x = x_;
    for (int j = 0; j < n; ++j) result_.x[j] = std::min(std::max(result_.x[j], p.lb[j]), p.ub[j]);
    result_.num_active = status == QpStatus::kNonConvex ? 0 : q_;
    if (status == QpStatus::kPrimalInfeasible) {
      // Weights y >= 0 (any sign on equalities) with sum y_i n_i = 0 and
      // sum y_i b_i > 0; reported as z = -side * y, scaled to max |z| = 1.
      double scale = 1;
      for (int k = 0; k < q_; ++k) scale = std::max(scale, std::abs(r_[k]));
      set_z(cert_id_, -cert_side_ / scale);
      for (int k = 0; k < q_; ++k) set_z(active_id_[k], active_side_[k] * r_[k] / scale);
    }
  }
  h_.noalias() = p.H * result_.x;
  result_.objective = 0.5 * result_.x.dot(h_) + p.g.dot(result_.x);
}

}  // namespace tvcbf
