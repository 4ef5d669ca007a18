#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tvcbf {
namespace {


int CountPairs(const std::vector<Shape>& robot, const std::vector<ObstacleModel>& obstacles) {
  int n = 0;
  for (const auto& o : obstacles) n += static_cast<int>(o.shapes.size());
  return n * static_cast<int>(robot.size());
}

bool Finite(const Pose& X) { return X.translation().allFinite() && X.rotation().allFinite(); }

constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative margin of a culling certificate (see the top of safety_filter.h).
constexpr double kCullMargin = 1e-6;
// Witness-point error allowance in the torque arm, relative to the bounding radius.
constexpr double kWitnessSlack = 1e-3;

}  // namespace

// The per-pair options the filter's configuration sets (params per obstacle).
static PairOptions PairOptionsOf(const SafetyFilterConfig& c) {
  PairOptions opt;
  opt.dhdt = c.dhdt;
  opt.danger = c.danger;
  opt.inflation = c.inflation;
  opt.rotation = c.rotation;
  opt.scaling = c.scaling;
  return opt;
}

namespace internal {

double TorqueArm(const Shape& s) {
  double tau = s.bounding_radius();
  switch (s.type()) {
    case ShapeType::kSphere: tau = 0; break;                                       // a = r u
    case ShapeType::kCapsule: tau = 0.5 * s.length(); break;                       // a = c + r u, |c| <= L/2
    case ShapeType::kPaddedPolygon: tau = s.bounding_radius() - s.radius(); break;  // a = v + r u
    default: break;
  }
  return tau + kWitnessSlack * s.bounding_radius();
}

double LambdaMaxBound(const Eigen::Matrix3d& S) {
  const double a = std::abs(S(1, 0)), b = std::abs(S(2, 0)), c = std::abs(S(2, 1));
  const double g = std::max({S(0, 0) + a + b, S(1, 1) + a + c, S(2, 2) + b + c});
  return std::max(g, 0.0);
}

}  // namespace internal

CbfQpSettings SafetyFilter::QpConfig(const SafetyFilterConfig& c) {
  CbfQpSettings q;
  q.u_min = c.u_min;
  q.u_max = c.u_max;
  q.weights = c.weights;
  q.relaxation_weight = c.relaxation_weight;
  q.relaxation = c.relaxation;
  q.qp = c.qp;
  return q;
}

SafetyFilter::SafetyFilter(const SafetyFilterConfig& config, std::vector<Shape> robot_shapes,
                           std::vector<ObstacleModel> obstacles)
    : config_(config),
      robot_(std::move(robot_shapes)),
      obstacles_(std::move(obstacles)),
      num_pairs_(CountPairs(robot_, obstacles_)),
      num_self_(static_cast<int>(config.self_pairs.size())),
      qp_(config.num_inputs, num_pairs_ + num_self_, QpConfig(config), "safety_filter") {
  const int n = config_.num_inputs;
  config_.weights = qp_.settings().weights;
  Validate(config_.params, "safety_filter.params");
  // Enumerations set from integers (e.g. a cast) must name a mode.
  const auto check_enum = [](auto value, const char* field) {
    if (EnumName(value) == "unknown") {
      ThrowInputError(std::string("safety_filter.") + field,
                      "must be one of " + EnumNameList<decltype(value)>() + ", got " +
                          std::to_string(static_cast<int>(value)));
    }
  };
  check_enum(config_.dhdt, "dhdt");
  check_enum(config_.danger, "danger");
  check_enum(config_.inflation, "inflation");
  check_enum(config_.class_k, "class_k");
  check_enum(config_.rotation, "rotation");
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    const std::string where = "obstacles[" + std::to_string(j) + "]";
    if (!obstacles_[j].params) obstacles_[j].params = config_.params;
    Validate(*obstacles_[j].params, where.c_str());
    if (!obstacles_[j].X_OP.empty() && obstacles_[j].X_OP.size() != obstacles_[j].shapes.size()) {
      ThrowInputError("safety_filter." + where + ".X_OP", "must be empty or have one pose per shape");
    }
    obstacles_[j].X_OP.resize(obstacles_[j].shapes.size());  // empty -> identity poses
  }
  // Self-collision rows: gamma, beta default to the global ones.
  if (!config_.self_gamma) config_.self_gamma = config_.params.gamma;
  if (!config_.self_beta) config_.self_beta = config_.params.beta;
  TVCBF_THROW_UNLESS(std::isfinite(*config_.self_gamma) && *config_.self_gamma > 0, "safety_filter.self_gamma",
                     "must be finite and > 0, got " + FormatNumber(*config_.self_gamma));
  TVCBF_THROW_UNLESS(std::isfinite(*config_.self_beta) && *config_.self_beta > 0, "safety_filter.self_beta",
                     "must be finite and > 0, got " + FormatNumber(*config_.self_beta));
  const int num_robot = static_cast<int>(robot_.size());
  for (int s = 0; s < num_self_; ++s) {
    const SelfCollisionPair& sp = config_.self_pairs[static_cast<size_t>(s)];
    const std::string where = "safety_filter.self_pairs[" + std::to_string(s) + "]";
    const std::string range = "must be in [0, " + std::to_string(num_robot) + ") (a robot primitive), got ";
    TVCBF_THROW_UNLESS(sp.a >= 0 && sp.a < num_robot, where + ".a", range + std::to_string(sp.a));
    TVCBF_THROW_UNLESS(sp.b >= 0 && sp.b < num_robot, where + ".b", range + std::to_string(sp.b));
    TVCBF_THROW_UNLESS(sp.a != sp.b, where, "must pair two different primitives, got a = b = " + std::to_string(sp.a));
  }
  Validate(config_.escape, "safety_filter");
  if (config_.escape.mode != EscapeMode::kNone) {
    const Eigen::VectorXd& lo = qp_.settings().u_min;
    const Eigen::VectorXd& hi = qp_.settings().u_max;
    for (int c = 0; c < n && !std::isfinite(config_.escape.speed); ++c) {
      TVCBF_THROW_UNLESS(std::isfinite(lo[c]) && std::isfinite(hi[c]), "safety_filter.escape_speed",
                         "must be finite when U is unbounded (u_min[" + std::to_string(c) + "] = " + FormatNumber(lo[c]) +
                             ", u_max[" + std::to_string(c) + "] = " + FormatNumber(hi[c]) + "), got inf");
    }
    std::vector<EscapeObstacle> eo;
    for (const ObstacleModel& o : obstacles_) eo.push_back({o.shapes, o.X_OP, o.params->beta});
    std::vector<std::pair<int, int>> self;
    for (const SelfCollisionPair& sp : config_.self_pairs) self.emplace_back(sp.a, sp.b);
    escape_.emplace(n, config_.escape, robot_, std::move(eo), std::move(self), *config_.self_beta, config_.scaling);
    trust_lo_.resize(n);
    trust_hi_.resize(n);
    last_escape_.resize(n);
    escape_offsets_.assign(static_cast<size_t>(num_pairs_), Eigen::Vector3d::Zero());
  }
  const int P = num_pairs_;
  const int M = num_pairs_ + num_self_;
  out_.u = qp_.fallback_command();
  out_.pairs.resize(P);
  out_.self.resize(num_self_);
  out_.active.assign(M, 0);
  out_.num_pairs = P;
  out_.num_self_pairs = num_self_;
  C_.resize(M, n);
  l_.resize(M);
  // Culling (never under kFiniteDifference: no rigorous dh/dt bound).
  // Obstacle primitive q -> (body j, shape l); pair k = i * num_obs_prims_ + q.
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    for (size_t l = 0; l < obstacles_[j].shapes.size(); ++l) {
      prim_body_.push_back(static_cast<int>(j));
      prim_index_.push_back(static_cast<int>(l));
    }
  }
  num_obs_prims_ = static_cast<int>(prim_body_.size());
  cull_ = config_.cull_far_pairs && config_.dhdt != DhDtMode::kFiniteDifference;
  if (cull_) {
    for (const Shape& sh : robot_) robot_bounds_.push_back({sh.bounding_radius(), sh.inscribed_radius(), internal::TorqueArm(sh)});
    for (int q = 0; q < num_obs_prims_; ++q) {
      const Shape& sh = obstacles_[static_cast<size_t>(prim_body_[q])].shapes[static_cast<size_t>(prim_index_[q])];
      obs_bounds_.push_back({sh.bounding_radius(), sh.inscribed_radius(), internal::TorqueArm(sh)});
    }
    prim_p_.resize(num_obs_prims_);
    prim_v_.resize(num_obs_prims_);
    prim_vn_.resize(num_obs_prims_);
    prim_delta_.resize(num_obs_prims_);
    body_wn_.resize(obstacles_.size());
    body_delta_.resize(obstacles_.size());
    for (std::vector<double>* v : {&tvU_, &twU_, &tv_, &tw_}) v->resize(robot_.size());
    tentative_.reserve(P);
    row_of_.resize(M);
    Cp_.resize(M, n);
    lp_.resize(M);
  }
}

void SafetyFilter::EvaluateRow(int k, const std::vector<RobotPrimitiveState>& robot,
                               const std::vector<ObstacleState>& obstacles, PairOptions& opt) {
  const int i = k / num_obs_prims_;
  const int q = k % num_obs_prims_;
  const ObstacleModel& model = obstacles_[static_cast<size_t>(prim_body_[q])];
  const ObstacleState& body = obstacles[static_cast<size_t>(prim_body_[q])];
  const RobotPrimitiveState& rp = robot[static_cast<size_t>(i)];
  const size_t l = static_cast<size_t>(prim_index_[q]);
  opt.params = *model.params;
  // The primitive's pose and motion from the body's.
  ObstacleState prim = body;
  const Pose& X_OP = model.X_OP[l];
  prim.X_WO = body.X_WO * X_OP;
  const Eigen::Vector3d r = prim.X_WO.translation() - body.X_WO.translation();
  prim.v_WO = body.v_WO + body.w_WO.cross(r);
  prim.X_WO_next = body.X_WO_next * X_OP;
  if (IsPoseDangerMode(opt.danger) && opt.params.k > 0 && !r.isZero(0)) {
    // The body's pose-error covariance carried to the primitive's origin
    // (first order: dp_P = dp_O - [r]x dtheta), the frame psi_D perturbs.
    const Matrix6d S = PrimitivePoseCovariance(PoseCovariance(body), r);
    prim.Sigma_p = S.topLeftCorner<3, 3>();
    prim.Sigma_ptheta = S.topRightCorner<3, 3>();
    prim.Sigma_theta = S.bottomRightCorner<3, 3>();
  }
  PairBarrier& pb = out_.pairs[k];
  pb = EvaluatePair(robot_[static_cast<size_t>(i)], rp.state, model.shapes[l], prim, opt);
  C_.row(k).noalias() = pb.grad_robot.transpose() * rp.J;
  l_[k] = -ClassK(config_.class_k, *model.params, pb.h) - pb.dhdt;
}

// Self pair t: row num_pairs_ + t (time-invariant):
// (grad_A^T J_a + grad_B^T J_b) u >= -self_gamma h, h = alpha* - self_beta.
void SafetyFilter::SelfRow(int t, const std::vector<RobotPrimitiveState>& robot) {
  const int k = num_pairs_ + t;
  const double self_beta = *config_.self_beta;
  const SelfCollisionPair& sp = config_.self_pairs[static_cast<size_t>(t)];
  const RobotPrimitiveState& ra = robot[static_cast<size_t>(sp.a)];
  const RobotPrimitiveState& rb = robot[static_cast<size_t>(sp.b)];
  const ScalingResult r = ComputeScaling(robot_[static_cast<size_t>(sp.a)], ra.state.X_WR,
                                         robot_[static_cast<size_t>(sp.b)], rb.state.X_WR, config_.scaling);
  SelfPairBarrier& sb = out_.self[static_cast<size_t>(t)];
  if (r.ok()) {
    sb.status = PairStatus::kOk;
    sb.alpha = r.alpha;
    sb.h = r.alpha - self_beta;
    sb.grad_a = r.grad_A;
    sb.grad_b = r.grad_B;
  } else {
    // As EvaluatePair on a failed solve: treated as a collision.
    sb.status = PairStatus::kScalingFailed;
    sb.alpha = 0;
    sb.h = -self_beta;
    sb.grad_a.setZero();
    sb.grad_b.setZero();
  }
  C_.row(k).noalias() = sb.grad_a.transpose() * ra.J;
  C_.row(k).noalias() += sb.grad_b.transpose() * rb.J;
  l_[k] = -*config_.self_gamma * sb.h;
}

void SafetyFilter::PackRow(int k) {
  Cp_.row(num_packed_) = C_.row(k);
  lp_[num_packed_] = l_[k];
  row_of_[num_packed_] = k;
  ++num_packed_;
}

bool SafetyFilter::RowBound::Certified(double tv, double tw) const {
  const double v = cv * tv, w = cw * tw;
  const double margin = kCullMargin * (scale + v + w);
  if (S - v - w > margin) return true;  // false for NaN / inf
  const double m = ClassKMinusLinearMin(class_k, *params, a_lb, c0 + cwa * tw);  // -inf: no bound
  return m + base - v > margin;
}

void SafetyFilter::Fallback(FilterStatus status) {
  qp_.SetFallback(status);
  out_.status = status;
  out_.u = qp_.fallback_command();
  std::fill(out_.active.begin(), out_.active.end(), 0);
}

const FilterOutput& SafetyFilter::Step(const std::vector<RobotPrimitiveState>& robot,
                                       const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref) {
  return Step(robot, obstacles, u_ref, config_.u_min, config_.u_max);
}

const FilterOutput& SafetyFilter::Step(const std::vector<RobotPrimitiveState>& robot,
                                       const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref,
                                       const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max) {
  const int n = config_.num_inputs;
  out_.max_slack = 0;
  out_.qp_status = QpStatus::kInvalidInput;
  out_.num_culled = 0;
  out_.num_solves = 0;
  out_.escaped = false;
  out_.escape_candidates = 0;
  out_.escape_solves = 0;
  out_.escape_h = out_.escape_h_relaxed = 0;
  was_escaping_ = escaping_;  // the previous tick's command was an escape
  escaping_ = false;
  // Input checks: sizes and finiteness.
  bool valid = robot.size() == robot_.size() && obstacles.size() == obstacles_.size() && u_ref.size() == n &&
               u_ref.allFinite();
  for (size_t i = 0; valid && i < robot.size(); ++i) {
    valid = robot[i].J.cols() == n && robot[i].J.allFinite() && Finite(robot[i].state.X_WR) &&
            robot[i].state.v_WR.allFinite();
  }
  for (size_t j = 0; valid && j < obstacles.size(); ++j) {
    const ObstacleState& o = obstacles[j];
    valid = Finite(o.X_WO) && o.v_WO.allFinite() && o.w_WO.allFinite() && o.Sigma_p.allFinite() &&
            (!IsPoseDangerMode(config_.danger) || (o.Sigma_theta.allFinite() && o.Sigma_ptheta.allFinite()));
  }
  out_.num_k_without_covariance = 0;
  if (!valid) {
    Fallback(FilterStatus::kInvalidInput);
    return out_;
  }
  for (size_t j = 0; j < obstacles.size(); ++j) {
    const ObstacleState& o = obstacles[j];
    if (obstacles_[j].params->k > 0 && o.Sigma_p.isZero(0) &&
        (!IsPoseDangerMode(config_.danger) || o.Sigma_theta.isZero(0))) {
      ++out_.num_k_without_covariance;
    }
  }
  if (cull_) return StepCulled(robot, obstacles, u_ref, u_min, u_max);

  // Barrier rows.
  PairOptions opt = PairOptionsOf(config_);
  for (int k = 0; k < num_pairs_; ++k) EvaluateRow(k, robot, obstacles, opt);
  for (int t = 0; t < num_self_; ++t) SelfRow(t, robot);

  const FilterStatus st = qp_.Solve(u_ref, C_, l_, u_min, u_max);
  out_.num_solves = 1;
  out_.status = st;
  out_.qp_status = qp_.qp_status();
  out_.u = qp_.u();
  out_.max_slack = qp_.max_slack();
  out_.active = qp_.active();
  if (st == FilterStatus::kRelaxed && escape_) Escape(robot, obstacles, u_ref, u_min, u_max, C_, l_, num_rows(), nullptr);
  return out_;
}

void SafetyFilter::Escape(const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
                          const Eigen::VectorXd& u_ref, const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max,
                          const Eigen::MatrixXd& C, const Eigen::VectorXd& l, int rows, const int* row_map) {
  EscapePlanner& e = *escape_;
  // psi_D's displacement of every pair (0 for k = 0): culled pairs evaluated
  // exactly first (their rows hold on U; the QP's rows are unchanged).
  PairOptions opt = PairOptionsOf(config_);
  for (int k = 0; k < num_pairs_; ++k) {
    const int q = k % num_obs_prims_;
    const ObstacleModel& model = obstacles_[static_cast<size_t>(prim_body_[q])];
    if (!(model.params->k > 0)) {
      escape_offsets_[k].setZero();
      continue;
    }
    if (out_.pairs[k].status == PairStatus::kCulled) {
      EvaluateRow(k, robot, obstacles, opt);
      --out_.num_culled;
    }
    const ObstacleState& body = obstacles[static_cast<size_t>(prim_body_[q])];
    const Eigen::Vector3d mean = body.X_WO * model.X_OP[static_cast<size_t>(prim_index_[q])].translation();
    escape_offsets_[k] = out_.pairs[k].p_D - mean;
  }
  const int best = e.Plan(robot, obstacles, out_.u, C, l, rows, u_min, u_max, was_escaping_ ? &last_escape_ : nullptr,
                          &escape_offsets_);
  out_.escape_candidates = e.num_candidates();
  out_.escape_h_relaxed = e.relaxed_score();
  out_.escape_h = e.best_score();
  out_.escape_solves = e.solves();
  if (best == e.relaxed_index()) return;  // the relaxation's command stays
  const Eigen::VectorXd& uc = e.best();
  bool blend = false;
  if (config_.escape.trust > 0) {
    // The relaxed QP again, over U and the trust box around the candidate.
    const double r = config_.escape.trust * (uc - e.origin()).norm();
    for (int c = 0; c < config_.num_inputs; ++c) {
      trust_lo_[c] = std::clamp(uc[c] - r, u_min[c], u_max[c]);
      trust_hi_[c] = std::clamp(uc[c] + r, u_min[c], u_max[c]);
    }
    const FilterStatus st = qp_.Solve(u_ref, C, l, trust_lo_, trust_hi_, rows);
    qp_.ResetFallback(u_min, u_max);  // the fallback stays the point of U nearest to zero, not of the trust box
    ++out_.num_solves;
    if ((st == FilterStatus::kOk || st == FilterStatus::kRelaxed) && qp_.u().allFinite()) {
      blend = e.Score(robot, qp_.u(), e.best_score()) >= e.best_score();  // no worse than the candidate
      out_.escape_solves = e.solves();
    }
  }
  out_.u = blend ? qp_.u() : uc;
  out_.escaped = true;
  last_escape_ = out_.u;
  escaping_ = true;
  // max_slack and the active rows at the command (rows' units, as the relaxation reports them).
  out_.max_slack = 0;
  std::fill(out_.active.begin(), out_.active.end(), 0);
  for (int p = 0; p < rows; ++p) {
    if (!(l[p] > -kInf)) continue;
    const double gap = C.row(p).dot(out_.u) - l[p];
    out_.max_slack = std::max(out_.max_slack, -gap);
    if (gap <= 1e-9 * (1 + std::abs(l[p]))) out_.active[static_cast<size_t>(row_map ? row_map[p] : p)] = 1;
  }
}

}  // namespace tvcbf

namespace tvcbf {

const FilterOutput& SafetyFilter::StepCulled(const std::vector<RobotPrimitiveState>& robot,
                                             const std::vector<ObstacleState>& obstacles, const Eigen::VectorXd& u_ref,
                                             const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max) {
  const int n = config_.num_inputs;
  PairOptions opt = PairOptionsOf(config_);
  const bool whole = config_.inflation == InflationMode::kWholeConstraint;
  const bool analytic = config_.dhdt == DhDtMode::kAnalytic;
  // The least-squares relaxations' optimum may lie outside U: rows certified
  // over U are then only dropped tentatively (checked at the optimum).
  const bool soft = config_.relaxation != RelaxationMode::kHardBounds;
  const bool clearance = config_.rotation == RotationMode::kClearance;
  // Per robot primitive: max over U of |J_v u| and |J_w u| (infinite when an
  // input with a nonzero column is unbounded; NaN-free).
  const bool bounds_ok = u_min.size() == n && u_max.size() == n;
  for (size_t i = 0; i < robot_.size(); ++i) {
    double tv = 0, tw = 0;
    for (int c = 0; bounds_ok && c < n; ++c) {
      const double nv = robot[i].J.col(c).head<3>().norm();
      const double nw = robot[i].J.col(c).tail<3>().norm();
      const double um = std::max(std::abs(u_min[c]), std::abs(u_max[c]));
      if (nv > 0) tv += nv * um;
      if (nw > 0) tw += nw * um;
    }
    tvU_[i] = bounds_ok && !std::isnan(tv) ? tv : kInf;
    twU_[i] = bounds_ok && !std::isnan(tw) ? tw : kInf;
  }
  // Per obstacle body: |w_O| and the psi_D displacement bound delta.
  for (size_t j = 0; j < obstacles_.size(); ++j) {
    const ObstacleState& o = obstacles[j];
    const double k = obstacles_[j].params->k;
    body_wn_[j] = o.w_WO.norm();
    if (!(k > 0)) {
      body_delta_[j] = 0;
    } else if (IsPoseDangerMode(config_.danger)) {
      body_delta_[j] = -1;  // per primitive, below
    } else if (config_.danger == DangerMode::kExact && o.Sigma_p != o.Sigma_p.transpose()) {
      body_delta_[j] = kInf;  // no bound on the exact refinement's offset: no culling
    } else {
      body_delta_[j] = k * std::sqrt(internal::LambdaMaxBound(o.Sigma_p));
    }
  }
  // Per obstacle primitive: origin position and velocity, as Step computes them.
  for (int q = 0; q < num_obs_prims_; ++q) {
    const size_t j = static_cast<size_t>(prim_body_[q]);
    const ObstacleState& body = obstacles[j];
    prim_p_[q] = body.X_WO * obstacles_[j].X_OP[static_cast<size_t>(prim_index_[q])].translation();
    const Eigen::Vector3d r = prim_p_[q] - body.X_WO.translation();
    prim_v_[q] = body.v_WO + body.w_WO.cross(r);
    prim_vn_[q] = prim_v_[q].norm();
    if (body_delta_[j] >= 0) {
      prim_delta_[q] = body_delta_[j];
    } else {
      // Pose modes: psi_D's offset lies in the k-ellipsoid of the primitive's
      // 6-D covariance (the body's carried to the primitive origin, as
      // EvaluateRow does), whose position marginal is the k-ellipsoid of its
      // position block, so |delta_p| <= k sqrt(lambda_max(position block)).
      // A non-PSD covariance gives no offset (DangerPoseOffset), within the bound.
      const double k = obstacles_[j].params->k;
      const Matrix6d S = r.isZero(0) ? PoseCovariance(body) : PrimitivePoseCovariance(PoseCovariance(body), r);
      prim_delta_[q] = k * std::sqrt(internal::LambdaMaxBound(S.topLeftCorner<3, 3>()));
    }
  }

  num_packed_ = 0;
  tentative_.clear();
  int num_culled = 0;
  int k = 0;
  for (size_t i = 0; i < robot_.size(); ++i) {
    const RobotPrimitiveState& rp = robot[i];
    const PrimBounds& A = robot_bounds_[i];
    const Eigen::Vector3d& r_A = rp.state.X_WR.translation();
    for (int q = 0; q < num_obs_prims_; ++q, ++k) {
      const size_t j = static_cast<size_t>(prim_body_[q]);
      const BarrierParams& prm = *obstacles_[j].params;
      const PrimBounds& B = obs_bounds_[q];
      // s_a exactly as EvaluatePair (ApproachSpeed inlined: the same operations).
      const Eigen::Vector3d d = r_A - prim_p_[q];
      const double z0 = d.norm();
      double a_v = 0;
      if (z0 > 1e-12) a_v = (prim_v_[q] - rp.state.v_WR).dot(d) / z0;
      double s_a = prm.b > 0 ? std::max(1.0, prm.b * a_v) : 1.0;
      if (!std::isfinite(s_a)) s_a = 1.0;
      const double s_l = whole ? s_a : 1.0;
      const double delta = prim_delta_[q];
      const double zl = std::max(0.0, z0 - delta);
      const double zu = z0 + delta;
      const double alpha_lb = zl / (A.R + s_a * B.R);
      const double N = 1.0 / (A.rho + s_l * B.rho);
      const double alpha_ub = zu * N;
      // kClearance scales the rotational term by min(1, beta / alpha_l).
      const double alpha_rot = clearance ? std::min(alpha_ub, prm.beta) : alpha_ub;
      const double dhdt_ub = analytic ? N * (prim_vn_[q] + alpha_rot * s_l * B.tau * body_wn_[j]) : 0.0;
      const double kappa_lb = ClassK(config_.class_k, prm, alpha_lb - prm.beta);
      const double S = kappa_lb - dhdt_ub;
      const double scale = std::abs(kappa_lb + prm.gamma * prm.beta) + prm.gamma * prm.beta + dhdt_ub;  // kLinear: gamma (alpha_lb + beta) + ...
      RowBound rb;
      rb.S = S;
      rb.cv = N;
      rb.cw = N * alpha_ub * A.tau;
      rb.scale = scale;
      // The alpha-wise bound: the rotational terms scale with the gradient
      // solve's alpha_l <= (s_a / s_l) alpha_h (alpha_h: the h solve's), so
      // row >= kappa(alpha_h - beta) - c alpha_h - N (|v_o| + t_v) - D_c with
      // c = rho N (s_l tau_B |w_o| [kFull only] + tau_A t_w), rho = s_a / s_l,
      // D_c = N s_l tau_B |w_o| beta [kClearance only], minimised over
      // alpha_h >= alpha_lb (ClassKMinusLinearMin; kappa is convex).
      const double rho = s_a / s_l;
      const double rot_o = analytic ? N * s_l * B.tau * body_wn_[j] : 0.0;
      rb.a_lb = alpha_lb;
      rb.c0 = clearance ? 0.0 : rho * rot_o;
      rb.cwa = rho * N * A.tau;
      rb.base = -(analytic ? N * prim_vn_[q] : 0.0) - (clearance ? rot_o * prm.beta : 0.0);
      rb.class_k = config_.class_k;
      rb.params = &prm;
      bool culled = false;
      if (rb.Certified(0, 0)) {  // certified at u = 0 (false for NaN / inf)
        culled = true;
        if (soft || !rb.Certified(tvU_[i], twU_[i])) {
          tentative_.push_back({k, rb});  // check at the solution
        }
      }
      if (!culled) {
        EvaluateRow(k, robot, obstacles, opt);
        PackRow(k);
        continue;
      }
      ++num_culled;
      PairBarrier& pb = out_.pairs[k];
      pb = PairBarrier{};
      pb.status = PairStatus::kCulled;
      pb.alpha = pb.alpha_lhs = alpha_lb;
      pb.h = alpha_lb - prm.beta;
      pb.a_v = a_v;
      pb.s_a = s_a;
      pb.p_D = prim_p_[q];
      C_.row(k).setZero();
      l_[k] = -kInf;
    }
  }
  // Self-collision rows (never culled).
  for (int t = 0; t < num_self_; ++t) {
    SelfRow(t, robot);
    PackRow(num_pairs_ + t);
  }

  // Solve over the kept rows; check the tentatively dropped rows at the
  // command and solve again while any that fails its check binds.
  FilterStatus st = qp_.Solve(u_ref, Cp_, lp_, u_min, u_max, num_packed_);
  int num_solves = 1;
  while (!tentative_.empty() && (st == FilterStatus::kOk || st == FilterStatus::kRelaxed)) {
    const Eigen::VectorXd& u = qp_.u_unclipped();  // the optimum (before a soft_bounds_clip clip)
    const Eigen::VectorXd& uc = qp_.u();            // the command (= u unless clipped)
    for (size_t i = 0; i < robot_.size(); ++i) {
      // Certified at both points: the row holds at the optimum (same
      // optimum) and at the clipped command (same max_slack).
      tv_[i] = std::max((robot[i].J.topRows<3>() * u).norm(), (robot[i].J.topRows<3>() * uc).norm());
      tw_[i] = std::max((robot[i].J.bottomRows<3>() * u).norm(), (robot[i].J.bottomRows<3>() * uc).norm());
    }
    bool resolve = false;
    for (size_t t = 0; t < tentative_.size();) {
      const Tentative& c = tentative_[t];
      const size_t i = static_cast<size_t>(c.k / num_obs_prims_);
      if (c.b.Certified(tv_[i], tw_[i])) {
        ++t;
        continue;
      }
      // Not certified at u*: evaluate exactly and keep the row from now on.
      EvaluateRow(c.k, robot, obstacles, opt);
      if (!(C_.row(c.k).dot(u) >= l_[c.k])) resolve = true;
      PackRow(c.k);
      --num_culled;
      tentative_[t] = tentative_.back();
      tentative_.pop_back();
    }
    if (!resolve) break;
    st = qp_.Solve(u_ref, Cp_, lp_, u_min, u_max, num_packed_);
    ++num_solves;
  }
  out_.num_culled = num_culled;
  out_.num_solves = num_solves;
  out_.status = st;
  out_.qp_status = qp_.qp_status();
  out_.u = qp_.u();
  out_.max_slack = qp_.max_slack();
  if (st == FilterStatus::kRelaxed && config_.relaxation == RelaxationMode::kSoftBoundsClip) {
    // Rows added after the last solve hold at its optimum but may be violated
    // at the clipped command, where the soft modes' max_slack is measured.
    for (int p = 0; p < num_packed_; ++p) {
      if (lp_[p] > -kInf) out_.max_slack = std::max(out_.max_slack, lp_[p] - Cp_.row(p).dot(out_.u));
    }
  }
  std::fill(out_.active.begin(), out_.active.end(), 0);
  const std::vector<char>& act = qp_.active();
  for (int p = 0; p < num_packed_; ++p) out_.active[static_cast<size_t>(row_of_[p])] = act[static_cast<size_t>(p)];
  if (st == FilterStatus::kRelaxed && escape_) {
    // The escape's commands are not the relaxed optimum: every row still
    // dropped only tentatively is evaluated first (rows dropped outright
    // hold on all of U, where the hard-bounds escape's commands lie).
    for (const Tentative& c : tentative_) {
      EvaluateRow(c.k, robot, obstacles, opt);
      PackRow(c.k);
      --num_culled;
    }
    tentative_.clear();
    out_.num_culled = num_culled;
    Escape(robot, obstacles, u_ref, u_min, u_max, Cp_, lp_, num_packed_, row_of_.data());
  }
  return out_;
}

}  // namespace tvcbf
