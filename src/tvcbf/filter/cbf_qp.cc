#include "tvcbf/filter/cbf_qp.h"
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

}  // namespace

std::string_view FilterStatusName(FilterStatus s) { return EnumName(s); }

CbfQp::CbfQp(int n, int m, const CbfQpSettings& settings, const char* where)
    : n_(n),
      m_(m),
      settings_(settings),
      qp_(std::max(n, 1), std::max(m, 0), settings.qp),
      relaxed_(std::max(n, 1) + std::max(m, 0), std::max(m, 0), settings.qp) {
  if (n < 1) ThrowInputError(std::string(where) + "." + "num_inputs", "must be >= 1, got " + std::to_string(n));
  if (m < 0) ThrowInputError(std::string(where) + "." + "num_rows", "must be >= 0, got " + std::to_string(m));
  if (settings_.u_min.size() != n) ThrowInputError(std::string(where) + "." + "u_min", "must have num_inputs = " + std::to_string(n) + " entries");
  if (settings_.u_max.size() != n) ThrowInputError(std::string(where) + "." + "u_max", "must have num_inputs = " + std::to_string(n) + " entries");
  if (settings_.weights.size() == 0) settings_.weights = Eigen::VectorXd::Ones(n);
  if (settings_.weights.size() != n) ThrowInputError(std::string(where) + "." + "weights", "must have num_inputs = " + std::to_string(n) + " entries");
  for (int i = 0; i < n; ++i) {
    std::ostringstream idx_os;
    idx_os << "[" << i << "]";
    const std::string idx = idx_os.str();
    if (std::isnan(settings_.u_min[i]) || std::isnan(settings_.u_max[i]) || settings_.u_min[i] > settings_.u_max[i]) {
      ThrowInputError(std::string(where) + "." + "u_min" + idx,
           "must satisfy u_min <= u_max, got u_min = " + FormatNumber(settings_.u_min[i]) + ", u_max = " + FormatNumber(settings_.u_max[i]));
    }
    if (!std::isfinite(settings_.weights[i]) || !(settings_.weights[i] > 0)) {
      ThrowInputError(std::string(where) + "." + "weights" + idx, "must be finite and > 0, got " + FormatNumber(settings_.weights[i]));
    }
  }
  if (settings_.relaxation != RelaxationMode::kHardBounds && settings_.relaxation != RelaxationMode::kSoftBounds &&
      settings_.relaxation != RelaxationMode::kSoftBoundsClip) {
    ThrowInputError(std::string(where) + "." + "relaxation",
                    "must be hard_bounds, soft_bounds or soft_bounds_clip, got " +
                        std::to_string(static_cast<int>(settings_.relaxation)));
  }
  if (!std::isfinite(settings_.relaxation_weight) || !(settings_.relaxation_weight > 0)) {
    ThrowInputError(std::string(where) + "." + "relaxation_weight", "must be finite and > 0, got " + FormatNumber(settings_.relaxation_weight));
  }
  H_ = settings_.weights.asDiagonal();
  g_.resize(n);
  ub_rows_ = Eigen::VectorXd::Constant(m, kInf);
  Hr_ = Eigen::MatrixXd::Zero(n + m, n + m);
  Hr_.topLeftCorner(n, n) = H_;
  Hr_.bottomRightCorner(m, m).diagonal().setConstant(settings_.relaxation_weight);
  gr_ = Eigen::VectorXd::Zero(n + m);
  lbr_.resize(n + m);
  ubr_.resize(n + m);
  lbr_.head(n) = settings_.u_min;
  ubr_.head(n) = settings_.u_max;
  lbr_.tail(m).setZero();
  ubr_.tail(m).setConstant(kInf);
  Cr_ = Eigen::MatrixXd::Zero(m, n + m);
  Cr_.rightCols(m).setIdentity();
  lr_.resize(m);
  ur_ = Eigen::VectorXd::Constant(m, kInf);
  fallback_ = Eigen::VectorXd::Zero(n).cwiseMax(settings_.u_min).cwiseMin(settings_.u_max);
  u_out_ = fallback_;
  u_unclipped_ = fallback_;
  active_.assign(m, 0);
  if (settings_.relaxation != RelaxationMode::kHardBounds) {
    const int nv = 2 * n + m;
    soft_.emplace(nv, n + m, settings_.qp);
    Hs_ = Eigen::MatrixXd::Zero(nv, nv);
    Hs_.topLeftCorner(n, n) = H_;
    Hs_.bottomRightCorner(n + m, n + m).diagonal().setConstant(settings_.relaxation_weight);
    gs_ = Eigen::VectorXd::Zero(nv);
    lbs_ = Eigen::VectorXd::Constant(nv, -kInf);
    ubs_ = Eigen::VectorXd::Constant(nv, kInf);
    lbs_.tail(m).setZero();  // s >= 0
    Cs_ = Eigen::MatrixXd::Zero(n + m, nv);
    Cs_.topLeftCorner(n, n).setIdentity();
    Cs_.block(0, n, n, n) = -Eigen::MatrixXd::Identity(n, n);
    Cs_.bottomRightCorner(m, m).setIdentity();
    ls_.resize(n + m);
    us_ = Eigen::VectorXd::Constant(n + m, kInf);
  }
}

FilterStatus CbfQp::SolveSoft(const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max, int k,
                              const Eigen::MatrixXd& C, const Eigen::VectorXd& l) {
  // Rows: u - t in [u_min, u_max] (n), then the first k barrier rows scaled to
  // unit norm with their slacks; the slacks of unused rows are fixed at 0.
  gs_.head(n_) = g_;
  ls_.head(n_) = u_min;
  us_.head(n_) = u_max;
  for (int p = 0; p < k; ++p) {
    // |C_p| without overflow for huge (finite) entries: scaled by the largest one first.
    const double amax = C.row(p).cwiseAbs().maxCoeff();
    const double norm = amax > 0 ? amax * (C.row(p) / amax).norm() : 0.0;
    const double scale = norm > 0 ? 1.0 / norm : 1.0;
    Cs_.block(n_ + p, 0, 1, n_) = scale * C.row(p);
    ls_[n_ + p] = scale * l[p];
  }
  ubs_.segment(2 * n_, k).setConstant(kInf);
  ubs_.tail(m_ - k).setZero();
  soft_->set_num_rows(n_ + k);
  const QpStatus st = soft_->Solve(Hs_, gs_, lbs_, ubs_, Cs_.topRows(n_ + k), ls_.head(n_ + k), us_.head(n_ + k));
  qp_status_ = st;
  if (st != QpStatus::kSolved || !soft_->result().x.head(n_).allFinite()) {
    SetFallback(FilterStatus::kFallback);
    if (st == QpStatus::kSolved) qp_status_ = QpStatus::kNumericalError;
    return status_;
  }
  status_ = FilterStatus::kRelaxed;
  u_out_ = soft_->result().x.head(n_);
  u_unclipped_ = u_out_;
  if (settings_.relaxation == RelaxationMode::kSoftBoundsClip) u_out_ = u_out_.cwiseMax(u_min).cwiseMin(u_max);
  const Eigen::VectorXd& z = soft_->result().z_constraints;
  for (int p = 0; p < k; ++p) active_[p] = z[n_ + p] != 0;
  return status_;
}

void CbfQp::SetFallback(FilterStatus status) {
  status_ = status;
  u_out_ = fallback_;
  u_unclipped_ = fallback_;
  max_slack_ = 0;
  std::fill(active_.begin(), active_.end(), 0);
}

FilterStatus CbfQp::Solve(const Eigen::VectorXd& u_ref, const Eigen::MatrixXd& C, const Eigen::VectorXd& l) {
  return Solve(u_ref, C, l, settings_.u_min, settings_.u_max);
}

FilterStatus CbfQp::Solve(const Eigen::VectorXd& u_ref, const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                          const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max) {
  return Solve(u_ref, C, l, u_min, u_max, m_);
}

FilterStatus CbfQp::Solve(const Eigen::VectorXd& u_ref, const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                          const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max, int num_rows) {
  max_slack_ = 0;
  left_bounds_ = false;
  qp_status_ = QpStatus::kInvalidInput;
  // u_min <= u_max, no NaN, and no lower bound +inf or upper bound -inf (an
  // empty or unbounded-away input set whose nearest point to zero is not finite).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const bool bounds_ok = u_min.size() == n_ && u_max.size() == n_ && !u_min.hasNaN() && !u_max.hasNaN() &&
                         (u_min.array() <= u_max.array()).all() && (u_min.array() < kInf).all() &&
                         (u_max.array() > -kInf).all();
  if (bounds_ok) ResetFallback(u_min, u_max);
  if (!bounds_ok || u_ref.size() != n_ || C.rows() != m_ || C.cols() != n_ || l.size() != m_ || num_rows < 0 ||
      num_rows > m_ || !u_ref.allFinite()) {
    SetFallback(FilterStatus::kInvalidInput);
    return status_;
  }
  // The rows in use: the first k (all of them unless the caller packs fewer).
  const int k = num_rows;
  const auto Ck = C.topRows(k);
  const auto lk = l.head(k);
  if (!Ck.allFinite() || lk.hasNaN()) {
    SetFallback(FilterStatus::kInvalidInput);
    return status_;
  }
  std::fill(active_.begin() + k, active_.end(), 0);
  lbr_.head(n_) = u_min;
  ubr_.head(n_) = u_max;
  g_.noalias() = -(settings_.weights.cwiseProduct(u_ref));
  qp_.set_num_rows(k);
  const QpStatus st = qp_.Solve(H_, g_, u_min, u_max, Ck, lk, ub_rows_.head(k));
  qp_status_ = st;
  if (st == QpStatus::kSolved) {
    status_ = FilterStatus::kOk;
    u_out_ = qp_.result().x;
    const Eigen::VectorXd& z = qp_.result().z_constraints;
    for (int p = 0; p < k; ++p) active_[p] = z[p] != 0;
  } else if (st == QpStatus::kPrimalInfeasible && soft_) {
    if (SolveSoft(u_min, u_max, k, C, l) != FilterStatus::kRelaxed) return status_;
    // The row violation at the final command, in the rows' own units.
    for (int p = 0; p < k; ++p) {
      if (l[p] > -kInf) max_slack_ = std::max(max_slack_, l[p] - C.row(p).dot(u_out_));
    }
    if (settings_.relaxation == RelaxationMode::kSoftBounds) {
      // The command may leave U; it must still be finite.
      for (int i = 0; i < n_; ++i) {
        const double tol = 1e-9 * (1.0 + std::abs(u_out_[i]));
        if (u_out_[i] < u_min[i] - tol || u_out_[i] > u_max[i] + tol) left_bounds_ = true;
      }
      return status_;
    }
  } else if (st == QpStatus::kPrimalInfeasible) {
    gr_.head(n_) = g_;
    Cr_.topLeftCorner(k, n_) = Ck;
    lr_.head(k) = lk;
    // Slacks of unused rows are fixed at 0 (they would be 0 at the optimum).
    ubr_.segment(n_, k).setConstant(kInf);
    ubr_.tail(m_ - k).setZero();
    relaxed_.set_num_rows(k);
    const QpStatus sr = relaxed_.Solve(Hr_, gr_, lbr_, ubr_, Cr_.topRows(k), lr_.head(k), ur_.head(k));
    qp_status_ = sr;
    if (sr != QpStatus::kSolved) {
      SetFallback(FilterStatus::kFallback);
      return status_;
    }
    status_ = FilterStatus::kRelaxed;
    u_out_ = relaxed_.result().x.head(n_);
    max_slack_ = k > 0 ? relaxed_.result().x.segment(n_, k).maxCoeff() : 0.0;
    const Eigen::VectorXd& z = relaxed_.result().z_constraints;
    for (int p = 0; p < k; ++p) active_[p] = z[p] != 0;
  } else {
    SetFallback(FilterStatus::kFallback);
    return status_;
  }
  // Verify the solver's answer: with extreme (finite) input the arithmetic
  // can overflow into an iterate outside U; that is a numerical failure.
  for (int i = 0; i < n_; ++i) {
    const double slack = 1e-6 * (1.0 + std::abs(u_out_[i]));
    if (!std::isfinite(u_out_[i]) || u_out_[i] < u_min[i] - slack || u_out_[i] > u_max[i] + slack) {
      SetFallback(FilterStatus::kFallback);
      qp_status_ = QpStatus::kNumericalError;
      return status_;
    }
  }
  u_out_ = u_out_.cwiseMax(u_min).cwiseMin(u_max);  // rounding-level excursions
  if (!soft_ || status_ == FilterStatus::kOk) u_unclipped_ = u_out_;
  if (status_ == FilterStatus::kOk) {
    // ... and an answer said to satisfy every barrier row must do so.
    for (int p = 0; p < k; ++p) {
      if (!(l[p] > -kInf)) continue;
      const double r = C.row(p).dot(u_out_);
      const double scale = 1.0 + std::abs(l[p]) + C.row(p).cwiseAbs().dot(u_out_.cwiseAbs());
      if (!(r >= l[p] - 1e-6 * scale)) {
        SetFallback(FilterStatus::kFallback);
        qp_status_ = QpStatus::kNumericalError;
        return status_;
      }
    }
  }
  return status_;
}

void CbfQp::ResetFallback(const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max) {
  if (u_min.size() != n_ || u_max.size() != n_ || !(u_min.array() <= u_max.array()).all()) return;
  for (int i = 0; i < n_; ++i) fallback_[i] = std::clamp(0.0, u_min[i], u_max[i]);
}

}  // namespace tvcbf
