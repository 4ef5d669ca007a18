#pragma once
// The escape planner (SafetyFilterConfig::escape, docs/safety_filter.md
// "Escape"): on a relaxed tick, when the one-step TVCBF-QP is infeasible
// (obstacles converging from several sides, a pinch), score a small set of
// constant candidate commands over a short horizon against the estimated
// obstacle motion, with the same alpha*, and return the one whose worst
// barrier along the horizon is largest.
//
// Prediction (t_m = m T / K, m = 1..K; T = horizon, K = steps):
//  - robot primitive i moves with the constant twist [v; w] = J_i u:
//    p_i(t) = p_i + t J_v u, R_i(t) = exp([t J_w u]x) R_i (exact for a planar
//    or any translating robot; for an arm the first-order prediction of the
//    forward kinematics, good while J changes little over T);
//  - obstacle j moves with its estimate's constant velocity: p_O(t) = p_O +
//    t v_WO, R_O(t) = exp([t w_WO]x) R_O, primitives at X_WO(t) X_OP (the
//    mean, shifted per pair by the caller's offsets: the filter passes
//    psi_D's p_D - mean; no s_a);
//  - the candidate's score is min over m and over every pair of
//    h = alpha*(robot primitive, obstacle primitive) - beta_j (the obstacle's
//    beta) and, for the self pairs, alpha*(a, b) - self_beta. A failed solve
//    counts as h = -beta (a collision, as EvaluatePair treats it).
//
// Candidates (at most MaxCandidates(n)), from u0 = the point of U nearest to
// zero (the fallback; 0 when 0 is in U), every one in U:
//   0. the incumbent: the previous tick's escape command (clipped to U) when
//      the filter escaped on the previous tick, else the relaxed solution;
//      then the relaxed solution if it is not the incumbent. A candidate
//      replaces the incumbent only with a score above the incumbent's plus
//      `hysteresis`, later ones must beat the best so far strictly; so the
//      escape never replaces the relaxed solution by a candidate that is not
//      better by the margin, and does not dither between near-equal ones;
//   1. u0 (stop);
//   2. rays u0 + s d to U's boundary, s = min(speed, the largest s with
//      u0 + s d in U): n = 2: 16 unit directions at 22.5 degree steps;
//      n = 1: +-1; n >= 3: +-e_i; a ray with s infinite (U unbounded that way
//      and speed infinite) or s = 0 is skipped;
//   3. the ray along the sum of the unit normals C_i / |C_i| of the rows
//      violated or active at the relaxed solution (the direction that raises
//      them all).
//
// Exact pruning (the result equals the unpruned evaluation): per pair,
// |z| / (R_A + R_B) <= alpha* <= |z| / (rho_A + rho_B) (bounding and
// inscribed radii, z the origins' offset), so a pair whose lower bound
// cannot lower the candidate's running minimum is not solved, and a
// candidate whose running minimum (or a pair's upper bound) falls to the
// incumbent's score is abandoned.
//
// Cost: at most MaxCandidates(n) x K x (pairs + self pairs) alpha* solves
// (without gradients), and never more than `max_solves` (the budget; the
// candidates not yet scored when it is spent are skipped and the best so far
// is kept). Everything is allocated in the constructor; Plan allocates nothing.

#include <cstdint>
#include <limits>
#include <vector>

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

enum class EscapeMode : std::uint8_t {
  kNone,     ///< the relaxation's command (the paper's filter)
  kHorizon,  ///< on relaxed ticks: the best constant candidate over the horizon, blended in through the QP
};

inline constexpr EnumNames<EscapeMode, 2> kEscapeModeNames{{{EscapeMode::kNone, "none"}, {EscapeMode::kHorizon, "horizon"}}};
constexpr const auto& NamesOf(EscapeMode) { return kEscapeModeNames; }

struct EscapeSettings {
  EscapeMode mode = EscapeMode::kNone;
  double horizon = 1.0;  ///< T (s), finite and > 0
  int steps = 10;        ///< K, in [1, 100]
  /// Largest Euclidean norm |u - u0| of a ray candidate (> 0; infinite: U's
  /// boundary). Needed (finite) when U is unbounded.
  double speed = std::numeric_limits<double>::infinity();
  /// Trust region of the QP blend (>= 0, finite): the relaxed QP is solved
  /// again over U intersected with the box |u_i - u_c,i| <= trust |u_c - u0|
  /// around the chosen candidate u_c, and its solution is the command when
  /// its own score is at least u_c's (else u_c). 0: the command is u_c.
  double trust = 0.25;
  /// Margin (in h) by which a candidate must beat the incumbent: the
  /// previous tick's escape command while escaping, else the relaxed
  /// solution (finite, >= 0). Keeps the escape from dithering between
  /// near-equal candidates tick by tick.
  double hysteresis = 0.05;
  /// Budget of alpha* solves per relaxed tick (>= 1).
  int max_solves = 4000;
};

/// Throws std::invalid_argument naming `where`.field and the value.
void Validate(const EscapeSettings& s, const char* where);

/// One rigid obstacle for the planner: its primitives at X_OP and its beta.
struct EscapeObstacle {
  std::vector<Shape> shapes;
  std::vector<Pose> X_OP;  ///< one per shape
  double beta = 1;
};

class EscapePlanner {
 public:
  /// n inputs; self pairs as index pairs into robot (kept apart by self_beta).
  EscapePlanner(int n, const EscapeSettings& settings, std::vector<Shape> robot, std::vector<EscapeObstacle> obstacles,
                std::vector<std::pair<int, int>> self_pairs, double self_beta, const ScalingSettings& scaling);

  static int MaxCandidates(int n) { return (n == 2 ? 16 : 2 * n) + 4; }

  /// Scores the candidates for this tick. robot: pose and J (6 x n) of each
  /// primitive; obstacles: estimates (X_WO, v_WO, w_WO); u_relaxed: the
  /// relaxation's command; rows C u >= l (first num_rows rows) for the
  /// ascent candidate; U = [u_min, u_max] with u_min <= u_max. Returns the
  /// index of the chosen candidate (relaxed_index(): the relaxed solution).
  /// previous: the command of the previous tick if it was an escape (the
  /// incumbent), else null. offsets: null, or one per obstacle pair (robot
  /// primitive major): a displacement of the obstacle primitive for that
  /// pair at every step (the filter passes psi_D's, p_D - mean, so the
  /// rollouts keep the noise margin of the rows). Kept until the next Plan.
  int Plan(const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
           const Eigen::VectorXd& u_relaxed, const Eigen::MatrixXd& C, const Eigen::VectorXd& l, int num_rows,
           const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max, const Eigen::VectorXd* previous = nullptr,
           const std::vector<Eigen::Vector3d>* offsets = nullptr);
  /// The relaxed solution's index in the last Plan's list (1 with a previous command, else 0).
  int relaxed_index() const { return relaxed_index_; }

  /// The score of command u over the horizon (the same prediction), with
  /// pruning against `floor`: the exact score if it is >= floor, otherwise
  /// some value < floor. Counts into solves().
  double Score(const std::vector<RobotPrimitiveState>& robot, const Eigen::VectorXd& u, double floor);

  /// After Plan: the chosen candidate, its score, the relaxed solution's.
  const Eigen::VectorXd& best() const { return best_; }
  double best_score() const { return best_score_; }
  double relaxed_score() const { return relaxed_score_; }
  int num_candidates() const { return num_candidates_; }  ///< candidates scored (or started)
  /// The last Plan's candidate list.
  int num_generated() const { return num_cand_; }
  Eigen::VectorXd candidate(int c) const { return candidates_.col(c); }
  int solves() const { return solves_; }                  ///< alpha* solves since the last Plan began
  /// The point of U nearest to zero (of the last Plan's bounds).
  const Eigen::VectorXd& origin() const { return u0_; }
  const EscapeSettings& settings() const { return settings_; }

 private:
  // Predicted obstacle primitive poses for every step (computed once per Plan).
  void PredictObstacles(const std::vector<ObstacleState>& obstacles);
  // Candidate u's score, abandoned (returning a value <= bar, or < bar when
  // !inclusive) as soon as it cannot exceed bar (>= bar when !inclusive).
  double Evaluate(const std::vector<RobotPrimitiveState>& robot, const Eigen::Ref<const Eigen::VectorXd>& u, double bar,
                  bool inclusive);
  // Appends the ray u0 + s d (d a unit vector) if s is finite and > 0.
  void AddRay(const Eigen::VectorXd& d, const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max);

  struct Bounds {
    double R = 0, rho = 0;
  };
  int n_;
  EscapeSettings settings_;
  std::vector<Shape> robot_;
  std::vector<EscapeObstacle> obstacles_;
  std::vector<std::pair<int, int>> self_;
  double self_beta_;
  ScalingSettings scaling_;
  std::vector<Bounds> robot_bounds_, obs_bounds_;
  std::vector<double> obs_beta_;
  std::vector<std::pair<size_t, size_t>> obs_shape_;  // obstacle primitive q -> (obstacle, shape) in obstacles_
  int num_obs_prims_ = 0;
  std::vector<Pose> obs_pred_;     // [step][obstacle primitive]
  std::vector<Pose> robot_pred_;   // [robot primitive] at one step
  Eigen::MatrixXd candidates_;     // n x MaxCandidates
  Eigen::VectorXd u0_, best_, dir_;
  int num_cand_ = 0;
  int relaxed_index_ = 0;
  const std::vector<Eigen::Vector3d>* offsets_ = nullptr;
  int num_candidates_ = 0;
  int solves_ = 0;
  double best_score_ = 0, relaxed_score_ = 0;
};

}  // namespace tvcbf
