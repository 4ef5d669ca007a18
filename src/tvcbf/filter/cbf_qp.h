#pragma once
// The CBF-QP shared by every barrier-based controller (our TVCBF filter and
// the circular-CBF baseline):
//
//   min_u  (u - u_ref)^T W (u - u_ref)   s.t.  u_min <= u <= u_max,  C u >= l
//
// and, when that is infeasible, the always-feasible slack relaxation
//
//   min_{u, s}  (u - u_ref)^T W (u - u_ref) + rho |s|^2
//   s.t.        u_min <= u <= u_max (kept hard),  s >= 0,  C u + s >= l.
//
// On a numerical failure or non-finite input the command is the fallback:
// the point of U nearest to zero. The command is always finite and in U.
// Everything is allocated in the constructor; Solve allocates nothing.

#include <cstdint>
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

struct CbfQpSettings {
  Eigen::VectorXd u_min, u_max;  ///< size n; +-infinity allowed
  Eigen::VectorXd weights;       ///< diagonal of W (> 0); empty: all ones
  double relaxation_weight = 1e6;  ///< rho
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
  FilterStatus status() const { return status_; }
  QpStatus qp_status() const { return qp_status_; }
  double max_slack() const { return max_slack_; }
  /// Per row: active at the solution.
  const std::vector<char>& active() const { return active_; }
  const Eigen::VectorXd& fallback_command() const { return fallback_; }
  const CbfQpSettings& settings() const { return settings_; }
  /// Sets the fallback command as the result (for callers that detect bad input themselves).
  void SetFallback(FilterStatus status);

 private:
  int n_, m_;
  CbfQpSettings settings_;
  DenseQp qp_, relaxed_;
  Eigen::MatrixXd H_, Hr_, Cr_;
  Eigen::VectorXd g_, ub_rows_, gr_, lbr_, ubr_, lr_, ur_, fallback_, u_out_;
  FilterStatus status_ = FilterStatus::kFallback;
  QpStatus qp_status_ = QpStatus::kInvalidInput;
  double max_slack_ = 0;
  std::vector<char> active_;
};

}  // namespace tvcbf
