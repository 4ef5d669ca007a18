#pragma once
// Dense strictly convex quadratic program
//
//   minimize    1/2 x^T H x + g^T x
//   subject to  lb <= x <= ub,   l <= C x <= u,
//
// H (n x n) symmetric positive definite, C (m x n). Entries of lb, ub, l, u
// may be -inf / +inf (one-sided or absent constraints); lb_j = ub_j and
// l_i = u_i are equality constraints.
//
// Solved exactly (up to rounding) by a dual active-set method of the
// Goldfarb-Idnani kind: it starts from the unconstrained minimiser (or from
// the previous solve's active set), adds one violated constraint at a time
// and drops constraints whose multiplier would become negative, keeping an
// orthogonal factorisation of the Cholesky-transformed working set. It
// terminates after finitely many steps with the optimum or a proof of primal
// infeasibility. Intended for the small dense QPs of safety filters
// (n from 1 to about 100, m up to a few hundred). See docs/qp.md.
//
// Multipliers (ProxSuite convention) satisfy at a solution
//
//   H x + g + z_bounds + C^T z_constraints = 0,
//
// with z > 0 only where the upper side is active, z < 0 only where the lower
// side is active (any sign for equalities), z = 0 on inactive constraints.
//
// DenseQp allocates all of its memory in the constructor; Solve() performs no
// heap allocation (provided the arguments bind to the Eigen::Ref parameters
// without a copy: pass Eigen::MatrixXd / VectorXd or column blocks of them,
// not expressions), never throws, and never leaves NaN in result().x.

#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

enum class QpStatus : std::uint8_t {
  kSolved,            ///< optimum found to the tolerance (x, multipliers valid)
  kPrimalInfeasible,  ///< no x satisfies the constraints; the multipliers hold a Farkas certificate
  kMaxIterations,     ///< iteration limit hit; x is the last iterate, clipped to the box
  kNumericalError,    ///< non-finite iterate (overflow); x is a finite fallback
  kNonConvex,         ///< H not (numerically) positive definite; x is the previous x, clipped
  kInvalidInput,      ///< wrong sizes, non-finite H/g/C, asymmetric H, NaN bounds, lb > ub, l > u;
                      ///< x is left as it was
};
std::string_view QpStatusName(QpStatus status);

inline constexpr EnumNames<QpStatus, 6> kQpStatusNames{{{QpStatus::kSolved, "solved"}, {QpStatus::kPrimalInfeasible, "primal_infeasible"}, {QpStatus::kMaxIterations, "max_iterations"}, {QpStatus::kNumericalError, "numerical_error"}, {QpStatus::kNonConvex, "non_convex"}, {QpStatus::kInvalidInput, "invalid_input"}}};
constexpr const auto& NamesOf(QpStatus) { return kQpStatusNames; }

struct QpSettings {
  /// Feasibility tolerance. A constraint lo <= c^T x is violated when
  /// lo - c^T x > tolerance * (|c| + |lo|) (|c| = 1 for bounds), likewise for
  /// the upper side; the solver stops when no constraint is violated.
  /// Stationarity and the multiplier signs hold to rounding (the final x and
  /// multipliers are recomputed from the factorised working set).
  double tolerance = 1e-9;
  /// Cap on working-set changes (each added or dropped constraint counts
  /// one); 0: automatic, 5 (n + m) + 100. A cold solve typically needs about
  /// as many changes as there are active constraints at the optimum.
  int max_iterations = 0;
  /// Start each solve from the previous successful solve's active set.
  bool warm_start = true;
  /// A constraint normal is treated as linearly dependent on the working set
  /// when its component outside the span, in the H^-1 metric, is at most this
  /// fraction of its norm. In (0, 1).
  double dependence_tolerance = 1e-10;
};

struct QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  Eigen::VectorXd x;              ///< solution (n); always finite, see docs/qp.md for failures
  Eigen::VectorXd z_bounds;       ///< signed multipliers of lb <= x <= ub (n)
  Eigen::VectorXd z_constraints;  ///< signed multipliers of l <= C x <= u (m)
  int iterations = 0;             ///< working-set changes (adds + drops) in this solve
  int num_active = 0;             ///< size of the final working set (bounds + rows)
  int num_warm_start = 0;         ///< constraints of the previous active set taken over
  /// 1/2 x^T H x + g^T x at the reported x (+inf for kInvalidInput).
  double objective = 0;
  bool ok() const { return status == QpStatus::kSolved; }
};

class DenseQp {
 public:
  /// n >= 1 variables, m >= 0 general constraints. Throws
  /// std::invalid_argument for bad n, m or settings. Allocates everything.
  DenseQp(int n, int m, const QpSettings& settings = {});

  /// Solves the QP; see the file comment. Only the lower triangle of H is
  /// used by the factorisation, but H must be symmetric to a relative 1e-10.
  /// When m = 0, C may be 0 x n or 0 x 0 and l, u empty. Returns
  /// result().status. Allocation-free, never throws.
  QpStatus Solve(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::VectorXd>& lb, const Eigen::Ref<const Eigen::VectorXd>& ub,
                 const Eigen::Ref<const Eigen::MatrixXd>& C, const Eigen::Ref<const Eigen::VectorXd>& l,
                 const Eigen::Ref<const Eigen::VectorXd>& u);

  const QpResult& result() const { return result_; }
  /// Forgets the stored active set: the next solve starts cold.
  void ResetWarmStart() { prev_q_ = 0; }
  int n() const { return n_; }
  int m() const { return m_; }
  /// The number of general constraints the next solves use, m' in [0, m()]
  /// (clamped; default m()): C, l and u must then have m' rows and
  /// result().z_constraints holds their multipliers in its first m' entries
  /// (the rest zero). For callers whose row count varies per solve (a
  /// filter that drops provably inactive rows); allocation-free. The warm
  /// start skips stored rows >= m'.
  void set_num_rows(int m);
  int num_rows() const { return mc_; }
  const QpSettings& settings() const { return settings_; }

 private:
  struct Problem;

  QpStatus Run(const Problem& p);
  bool Factorize(const Problem& p);
  void EnsureJ();
  void ComputeD(const Problem& p, int id, int side);
  void AddToWorkingSet(int id, int side, double multiplier);
  void DropFromWorkingSet(int k);
  bool Recompute(const Problem& p);
  bool RecomputeDualFeasible(const Problem& p, bool& hit_limit);
  bool SelectViolated(const Problem& p, int& id, int& side, double& slack);
  void Finish(const Problem& p, QpStatus status);

  int n_, m_;
  int mc_;  // rows of the current solves (set_num_rows), <= m_
  QpSettings settings_;
  QpResult result_;

  // Cholesky factor H = L L^T, and J = L^-T Q (Q orthogonal) with
  // J^T N = [R; 0] for the working-set normals N (n x q): columns 0..q-1 of J
  // correspond to the working set.
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt_;
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd x_, d_, z_, r_, u_, w_, v_, h_, cx_, row_norm_;
  std::vector<int> active_id_, active_side_, prev_id_, prev_side_;
  std::vector<char> in_set_;
  int max_iterations_ = 0;  // effective limit
  int q_ = 0, prev_q_ = 0, num_warm_ = 0, iterations_ = 0;
  bool j_ready_ = false;  // J_ formed for the current H
  int ignore_id_ = -1;    // a dependent, consistent constraint skipped by the selection
  // Farkas certificate of the last infeasibility, as (constraint, side, weight).
  int cert_id_ = -1, cert_side_ = 0;
};

}  // namespace tvcbf
