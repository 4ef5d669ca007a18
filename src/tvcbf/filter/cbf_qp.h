#pragma once
// The CBF-QP shared by every barrier-based controller (our TVCBF filter and
// the circular-CBF baseline):
//
//   min_u  (u - u_ref)^T W (u - u_ref)   s.t.  u_min <= u <= u_max,  C u >= l
//
// and, when that is infeasible, an always-feasible relaxation chosen by
// CbfQpSettings::relaxation (RelaxationMode):
//
//  - kHardBounds (default): the slack relaxation with U kept hard,
//
//      min_{u, s}  (u - u_ref)^T W (u - u_ref) + rho |s|^2
//      s.t.        u_min <= u <= u_max,  s >= 0,  C u + s >= l;
//
//  - kSoftBounds: the least squared violation over the barrier rows and the
//    box rows together, with the objective as the tie-breaker (a penalty
//    with weight rho: exact lexicographic order only as rho -> infinity),
//
//      min_{u, s, t}  (u - u_ref)^T W (u - u_ref) + rho (|s|^2 + |t|^2)
//      s.t.           s >= 0,  C_i u / |C_i| + s_i >= l_i / |C_i|,
//                     u_min <= u - t <= u_max,
//
//    i.e. each barrier row scaled to unit Euclidean norm (|C_i| = 1 for a
//    zero row), so its slack s_i is the distance of u from the row's
//    half-space in input units, the same units as the box rows' violation
//    (|t_i| is the distance of u_i from [u_min_i, u_max_i]). This models,
//    roughly, what a solver that treats the input bounds as ordinary rows,
//    equilibrates its problem and returns its iterate on an undetected
//    infeasibility gives (ProxQP's dense solver before 2024, for problems
//    without equality rows; its Ruiz equilibration is not exactly this unit
//    row scaling): the command may leave U;
//  - kSoftBoundsClip: kSoftBounds, then the command clipped to U (what a
//    caller that clips the solver's output to the limits gets).
//
// The relaxations are entered only when the QP with U hard is infeasible; a
// feasible QP gives the same command in every mode. max_slack is the
// largest row slack (kHardBounds) or the largest row violation
// max_i (l_i - C_i u) at the final command (soft modes), in the rows' units.
// On a numerical failure or non-finite input the command is the fallback:
// the point of U nearest to zero. The command is always finite, and in U
// except under kSoftBounds on a relaxed tick. Everything is allocated in the
// constructor; Solve allocates nothing.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/qp/dense_qp.h"
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

enum class FilterStatus : std::uint8_t {
  kOk,            ///< the CBF-QP was solved
  kRelaxed,       ///< infeasible; the slack relaxation was solved (see max_slack)
  kFallback,      ///< the QPs failed numerically; u is the fallback command
  kInvalidInput,  ///< non-finite or mis-sized input; u is the fallback command
};
std::string_view FilterStatusName(FilterStatus status);

inline constexpr EnumNames<FilterStatus, 4> kFilterStatusNames{{{FilterStatus::kOk, "ok"}, {FilterStatus::kRelaxed, "relaxed"}, {FilterStatus::kFallback, "fallback"}, {FilterStatus::kInvalidInput, "invalid_input"}}};
constexpr const auto& NamesOf(FilterStatus) { return kFilterStatusNames; }

/// What the CBF-QP does when it is infeasible (see the top of this file).
enum class RelaxationMode : std::uint8_t {
  kHardBounds,      ///< slack on the barrier rows, U kept hard (default)
  kSoftBounds,      ///< least squared violation over barrier and box rows together; u may leave U
  kSoftBoundsClip,  ///< kSoftBounds, then u clipped to U
};

inline constexpr EnumNames<RelaxationMode, 3> kRelaxationModeNames{{{RelaxationMode::kHardBounds, "hard_bounds"}, {RelaxationMode::kSoftBounds, "soft_bounds"}, {RelaxationMode::kSoftBoundsClip, "soft_bounds_clip"}}};
constexpr const auto& NamesOf(RelaxationMode) { return kRelaxationModeNames; }

struct CbfQpSettings {
  Eigen::VectorXd u_min, u_max;  ///< size n; +-infinity allowed
  Eigen::VectorXd weights;       ///< diagonal of W (> 0); empty: all ones
  double relaxation_weight = 1e6;  ///< rho
  RelaxationMode relaxation = RelaxationMode::kHardBounds;
  QpSettings qp;
};

class CbfQp {
 public:
  /// n inputs, m barrier rows. Throws std::invalid_argument naming
  /// `where`.field and the value on a bad setting.
  CbfQp(int n, int m, const CbfQpSettings& settings, const char* where = "safety_filter");

  /// Solves for the rows C (m x n) and bounds l. Returns the status; the
  /// command and diagnostics are in the accessors.
  FilterStatus Solve(const Eigen::VectorXd& u_ref, const Eigen::MatrixXd& C, const Eigen::VectorXd& l);
  /// The same with this tick's input bounds in place of the settings' (for
  /// state-dependent limits such as joint-position limits turned into
  /// velocity bounds); needs u_min <= u_max. The fallback is the point of
  /// these bounds nearest to zero.
  FilterStatus Solve(const Eigen::VectorXd& u_ref, const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                     const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max);
  /// The same with only the first num_rows rows of C and l (in [0, m]; C
  /// and l keep their m rows of storage, the rest is ignored): for callers
  /// whose row count varies per solve. active() holds the used rows'
  /// flags first, zeros after. Allocation-free like the others.
  FilterStatus Solve(const Eigen::VectorXd& u_ref, const Eigen::MatrixXd& C, const Eigen::VectorXd& l,
                     const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max, int num_rows);

  int num_inputs() const { return n_; }
  int num_rows() const { return m_; }
  const Eigen::VectorXd& u() const { return u_out_; }
  /// The relaxation's solution before the clip: u() except under
  /// kSoftBoundsClip on a relaxed tick, where u() is this clipped to U.
  const Eigen::VectorXd& u_unclipped() const { return u_unclipped_; }
  FilterStatus status() const { return status_; }
  /// Under kSoftBounds on a relaxed tick: the command left U (by more than rounding).
  bool left_bounds() const { return left_bounds_; }
  QpStatus qp_status() const { return qp_status_; }
  double max_slack() const { return max_slack_; }
  /// Per row: active at the solution.
  const std::vector<char>& active() const { return active_; }
  const Eigen::VectorXd& fallback_command() const { return fallback_; }
  const CbfQpSettings& settings() const { return settings_; }
  /// Sets the fallback command as the result (for callers that detect bad input themselves).
  void SetFallback(FilterStatus status);
  /// Sets the fallback command to the point of [u_min, u_max] nearest to zero
  /// (each Solve does so for its bounds; for a caller whose last Solve had
  /// other bounds than its input set, e.g. the escape's trust box).
  /// u_min <= u_max of size n, else nothing changes. Allocation-free.
  void ResetFallback(const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max);

 private:
  int n_, m_;
  CbfQpSettings settings_;
  FilterStatus SolveSoft(const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max, int k,
                         const Eigen::MatrixXd& C, const Eigen::VectorXd& l);

  DenseQp qp_, relaxed_;
  Eigen::MatrixXd H_, Hr_, Cr_;
  Eigen::VectorXd g_, ub_rows_, gr_, lbr_, ubr_, lr_, ur_, fallback_, u_out_;
  // kSoftBounds / kSoftBoundsClip: variables [u (n), t (n), s (m)], rows
  // [box rows u - t (n); scaled barrier rows (m)] (allocated only in those modes).
  std::optional<DenseQp> soft_;
  Eigen::MatrixXd Hs_, Cs_;
  Eigen::VectorXd gs_, lbs_, ubs_, ls_, us_;
  Eigen::VectorXd u_unclipped_;
  bool left_bounds_ = false;
  FilterStatus status_ = FilterStatus::kFallback;
  QpStatus qp_status_ = QpStatus::kInvalidInput;
  double max_slack_ = 0;
  std::vector<char> active_;
};

}  // namespace tvcbf
