// The barrier of one pair and the TVCBF-QP safety filter
// (tvcbf/barrier/barrier.h, tvcbf/filter/safety_filter.h).

#include <limits>
#include <sstream>

#include "common.h"
#include "tvcbf/barrier/states.h"
#include "tvcbf/filter/safety_filter.h"
#include "tvcbf/common/check.h"

namespace tvcbf::python {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

/// Pose-valued argument that may be None (identity).
Pose PoseOr(const std::optional<Pose>& X) { return X.value_or(Pose()); }

/// The inputs of SafetyFilter.step with their sizes checked (ValueError
/// naming the argument); values (finiteness) are left to the filter, which
/// reports them as status "invalid_input".
void CheckStepSizes(const SafetyFilter& f, int num_robot_shapes, int num_obstacles,
                    const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles) {
  const int n = f.config().num_inputs;
  if (static_cast<int>(robot.size()) != num_robot_shapes) {
    throw InputError("robot must have one RobotPrimitiveState per robot shape (" +
                                std::to_string(num_robot_shapes) + "), got " + std::to_string(robot.size()));
  }
  for (size_t i = 0; i < robot.size(); ++i) {
    if (robot[i].J.cols() != n) {
      throw InputError("robot[" + std::to_string(i) + "].jacobian must be 6 x num_inputs = 6 x " +
                                  std::to_string(n) + ", got 6 x " + std::to_string(robot[i].J.cols()));
    }
  }
  if (static_cast<int>(obstacles.size()) != num_obstacles) {
    throw InputError("obstacles must have one ObstacleState per obstacle model (" +
                                std::to_string(num_obstacles) + "), got " + std::to_string(obstacles.size()));
  }
}

/// list[(a, b)] <-> SafetyFilterConfig::self_pairs.
std::vector<SelfCollisionPair> ToSelfPairs(const std::vector<std::pair<int, int>>& pairs) {
  std::vector<SelfCollisionPair> out;
  out.reserve(pairs.size());
  for (const auto& [a, b] : pairs) out.push_back({a, b});
  return out;
}

std::vector<std::pair<int, int>> FromSelfPairs(const std::vector<SelfCollisionPair>& pairs) {
  std::vector<std::pair<int, int>> out;
  out.reserve(pairs.size());
  for (const SelfCollisionPair& p : pairs) out.emplace_back(p.a, p.b);
  return out;
}

/// SafetyFilter plus what the C++ class does not expose (its sizes).
struct PySafetyFilter {
  PySafetyFilter(const SafetyFilterConfig& config, std::vector<Shape> robot_shapes,
                 std::vector<ObstacleModel> obstacles)
      : num_robot(static_cast<int>(robot_shapes.size())),
        num_obstacles(static_cast<int>(obstacles.size())),
        filter(config, std::move(robot_shapes), std::move(obstacles)) {}
  int num_robot, num_obstacles;
  SafetyFilter filter;
  bool warned_k_without_covariance = false;

  /// One RuntimeWarning per filter the first time k > 0 meets a zero covariance.
  const FilterOutput& Checked(const FilterOutput& out) {
    if (out.num_k_without_covariance > 0 && !warned_k_without_covariance) {
      warned_k_without_covariance = true;
      const int rc = PyErr_WarnEx(PyExc_RuntimeWarning,
                   ("SafetyFilter.step: k > 0 but " + std::to_string(out.num_k_without_covariance) +
                    " obstacle(s) have a zero position_covariance, so k has no effect on them (psi_D is the mean); "
                    "fill it from the estimator, e.g. ObstacleState.from_estimate(kf.estimate), or set k = 0 "
                    "(FilterOutput.num_k_without_covariance counts them every tick; warned once per filter)")
                       .c_str(),
                   1);
      if (rc < 0) throw py::error_already_set();  // warnings turned into errors
    }
    return out;
  }
};

}  // namespace

void BindFilter(py::module_& m) {
  // ---------------------------------------------------------------- barrier
  py::class_<BarrierParams> params(m, "BarrierParams", R"doc(
Barrier parameters: h = alpha* - beta, constraint dh/dt >= -gamma h; k is the
Mahalanobis radius of the noise-aware pose psi_D (0: off), b the gain of the
actuation-aware inflation s_a = max(1, b a_v) (0: off).
)doc");
  params.def(py::init([](double gamma, double beta, double k, double b, double gamma2) {
               return BarrierParams{gamma, beta, k, b, gamma2};
             }),
             py::arg("gamma") = BarrierParams{}.gamma, py::arg("beta") = BarrierParams{}.beta,
             py::arg("k") = BarrierParams{}.k, py::arg("b") = BarrierParams{}.b, py::arg("gamma2") = BarrierParams{}.gamma2,
             "BarrierParams(gamma, beta, k, b, gamma2) with BarrierParams' C++ defaults (the signature shows them); "
             "not validated until used (or validate()).");
  params.def_readwrite("gamma", &BarrierParams::gamma, "Class-K gain (> 0).");
  params.def_readwrite("beta", &BarrierParams::beta, "Offset of h = alpha* - beta (> 0).");
  params.def_readwrite("k", &BarrierParams::k, "Mahalanobis radius of psi_D (>= 0; 0 disables).");
  params.def_readwrite("b", &BarrierParams::b, "Inflation gain of s_a (>= 0; 0 disables).");
  params.def_readwrite("gamma2", &BarrierParams::gamma2, "class_k='quadratic': kappa(h) = gamma h + gamma2 h^2 for h >= 0 (>= 0).");
  params.def(
      "validate", [](const BarrierParams& p, const std::string& where) { Validate(p, where.c_str()); },
      py::arg("where") = "barrier", "Raises ValueError naming '<where>.<field>' if a parameter is out of range.");
  params.def("__repr__", [](const BarrierParams& p) {
    return "BarrierParams(gamma=" + Fmt(p.gamma) + ", beta=" + Fmt(p.beta) + ", k=" + Fmt(p.k) + ", b=" + Fmt(p.b) +
           ", gamma2=" + Fmt(p.gamma2) + ")";
  });
  Copyable(params);

  py::class_<ObstacleState> obs(m, "ObstacleState", R"doc(
An obstacle as the estimator sees it (C++ ObstacleState): mean pose (X_WO),
velocity of its origin (v_WO), angular velocity in the world (w_WO), position
covariance (Sigma_p, used when k > 0), the orientation covariance
(Sigma_theta, of the world-frame small rotation dtheta, R_true = exp([dtheta]x) R)
and the position-orientation cross covariance (Sigma_ptheta = E[dp dtheta^T]),
both used by danger='pose' / 'pose_exact' only, and for dhdt='finite_difference'
the predicted pose pose_next (X_WO_next) at t + fd_dt.
)doc");
  obs.def(py::init([](std::optional<Pose> pose, ArrayLike velocity, ArrayLike angular_velocity,
                      ArrayLike position_covariance, std::optional<Pose> pose_next, double fd_dt,
                      ArrayLike orientation_covariance, ArrayLike cross_covariance) {
            ObstacleState o;
            o.X_WO = PoseOr(pose);
            if (!velocity.is_none()) o.v_WO = ToVec3(velocity, "ObstacleState.velocity");
            if (!angular_velocity.is_none()) o.w_WO = ToVec3(angular_velocity, "ObstacleState.angular_velocity");
            if (!position_covariance.is_none()) {
              o.Sigma_p = ToMat3(position_covariance, "ObstacleState.position_covariance");
            }
            if (!orientation_covariance.is_none()) {
              o.Sigma_theta = ToMat3(orientation_covariance, "ObstacleState.orientation_covariance");
            }
            if (!cross_covariance.is_none()) {
              o.Sigma_ptheta = ToMat3(cross_covariance, "ObstacleState.cross_covariance");
            }
            o.X_WO_next = PoseOr(pose_next);
            o.fd_dt = fd_dt;
            return o;
          }),
          py::arg("pose") = py::none(), py::arg("velocity") = py::none(), py::arg("angular_velocity") = py::none(),
          py::arg("position_covariance") = py::none(), py::arg("pose_next") = py::none(), py::arg("fd_dt") = 0.0,
          py::arg("orientation_covariance") = py::none(), py::arg("cross_covariance") = py::none(),
          "ObstacleState(pose=Pose(), velocity=0, angular_velocity=0, position_covariance=0, pose_next=Pose(), "
          "fd_dt=0, orientation_covariance=0, cross_covariance=0).");
  obs.def_readwrite("pose", &ObstacleState::X_WO, "Mean pose X_WO.");
  EigenProperty(obs, "velocity", &ObstacleState::v_WO, "ObstacleState.velocity", "v_WO (3,), m/s.");
  EigenProperty(obs, "angular_velocity", &ObstacleState::w_WO, "ObstacleState.angular_velocity",
                "w_WO (3,), rad/s, world frame.");
  EigenProperty(obs, "position_covariance", &ObstacleState::Sigma_p, "ObstacleState.position_covariance",
                "Sigma_p (3, 3), m^2.");
  EigenProperty(obs, "orientation_covariance", &ObstacleState::Sigma_theta, "ObstacleState.orientation_covariance",
                "Sigma_theta (3, 3), rad^2: covariance of the world-frame small rotation dtheta (danger='pose' modes).");
  EigenProperty(obs, "cross_covariance", &ObstacleState::Sigma_ptheta, "ObstacleState.cross_covariance",
                "Sigma_ptheta = E[dp dtheta^T] (3, 3), m rad (danger='pose' modes).");
  obs.def_readwrite("pose_next", &ObstacleState::X_WO_next, "Predicted mean pose at t + fd_dt (finite difference).");
  obs.def_readwrite("fd_dt", &ObstacleState::fd_dt, "Time step of pose_next (s).");
  obs.def_static(
      "from_estimate",
      [](const CvKalmanEstimate& e, ArrayLike rotation, ArrayLike angular_velocity, double fd_dt) {
        const Eigen::Matrix3d R = rotation.is_none() ? Eigen::Matrix3d::Identity()
                                                     : ToMat3(rotation, "ObstacleState.from_estimate.rotation");
        const Eigen::Vector3d w = angular_velocity.is_none()
                                      ? Eigen::Vector3d::Zero()
                                      : ToVec3(angular_velocity, "ObstacleState.from_estimate.angular_velocity");
        return ObstacleStateFrom(e, R, w, fd_dt);
      },
      py::arg("estimate"), py::arg("rotation") = py::none(), py::arg("angular_velocity") = py::none(),
      py::arg("fd_dt") = 0.0, R"doc(
From a CvKalmanEstimate: pose (mean position, `rotation` (3, 3), default the
identity), velocity = the mean velocity, position_covariance = its position
block, angular_velocity as given (the Kalman filter estimates no
orientation). fd_dt > 0 also sets pose_next (the pose advanced by fd_dt).
)doc");
  obs.def_static(
      "from_estimate", [](const PoseEstimate& e, double fd_dt) { return ObstacleStateFrom(e, fd_dt); },
      py::arg("estimate"), py::arg("fd_dt") = 0.0, R"doc(
From a PoseEstimate (PoseEkf): the mean pose and twist, the position and
orientation covariances and their cross covariance (danger='pose' modes).
)doc");
  Copyable(obs);

  py::class_<PrimitiveState> prim(m, "PrimitiveState",
                                 "A robot primitive's pose X_WR and origin velocity v_WR, for evaluate_pair (one pair). "
                                 "SafetyFilter.step takes RobotPrimitiveState, which adds the Jacobian J (planar robots: "
                                 "planar_robot_states).");
  prim.def(py::init([](std::optional<Pose> pose, ArrayLike velocity) {
             PrimitiveState s;
             s.X_WR = PoseOr(pose);
             if (!velocity.is_none()) s.v_WR = ToVec3(velocity, "PrimitiveState.velocity");
             return s;
           }),
           py::arg("pose") = py::none(), py::arg("velocity") = py::none(),
           "PrimitiveState(pose=Pose(), velocity=[0, 0, 0]).");
  prim.def_readwrite("pose", &PrimitiveState::X_WR, "Pose X_WR.");
  EigenProperty(prim, "velocity", &PrimitiveState::v_WR, "PrimitiveState.velocity",
                "Velocity of the primitive's origin (3,), for the approach speed a_v.");
  Copyable(prim);

  py::class_<PairOptions> opts(m, "PairOptions", "Options of evaluate_pair (tvcbf/barrier/barrier.h).");
  opts.def(py::init([](const BarrierParams& p, const std::string& dhdt, const std::string& danger,
                       const std::string& inflation, int exact_iterations, std::optional<ScalingSettings> scaling,
                       const std::string& rotation) {
             PairOptions o;
             o.rotation = ParseEnum<RotationMode>(rotation, "rotation");
             o.params = p;
             o.dhdt = ParseEnum<DhDtMode>(dhdt, "dhdt");
             o.danger = ParseEnum<DangerMode>(danger, "danger");
             o.inflation = ParseEnum<InflationMode>(inflation, "inflation");
             o.exact_iterations = exact_iterations;
             if (scaling) o.scaling = *scaling;
             return o;
           }),
           py::arg("params") = BarrierParams{}, py::arg("dhdt") = "analytic", py::arg("danger") = "paper",
           py::arg("inflation") = "right_hand_side", py::arg("exact_iterations") = 8, py::arg("scaling") = py::none(),
           py::arg("rotation") = "full",
           "PairOptions(params=BarrierParams(), dhdt='analytic', danger='paper', inflation='right_hand_side', "
           "exact_iterations=8, scaling=ScalingSettings(), rotation='full').");
  opts.def_readwrite("params", &PairOptions::params, "BarrierParams.");
  EnumProperty(opts, "dhdt", &PairOptions::dhdt, "\"analytic\" (grad_B . twist), \"finite_difference\" (over pose_next) or \"static\" (0).");
  EnumProperty(opts, "danger", &PairOptions::danger, "\"paper\" (eq:p_danger), \"exact\" (iterative worst case over the k-ellipsoid), \"pose\" (linearised worst pose on the 6-D position-orientation k-ellipsoid) or \"pose_exact\" (its iterative refinement).");
  EnumProperty(opts, "inflation", &PairOptions::inflation, "\"right_hand_side\" (s_a only in -gamma h, the paper's wording) or \"whole_constraint\".");
  EnumProperty(opts, "rotation", &PairOptions::rotation, "\"full\" (grad_theta . w_o) or \"clearance\" (times min(1, beta / alpha), docs/spinning.md).");
  opts.def_readwrite("exact_iterations", &PairOptions::exact_iterations, "danger='exact' / 'pose_exact': refinement iterations.");
  opts.def_readwrite("scaling", &PairOptions::scaling, "ScalingSettings of the alpha* solves.");
  Copyable(opts);

  py::class_<PairBarrier> pair(m, "PairBarrier", "The barrier of one robot primitive x obstacle primitive pair.");
  pair.def_property_readonly(
      "status", [](const PairBarrier& p) { return std::string(EnumName(p.status)); },
      "\"ok\", \"scaling_failed\" (then alpha = 0, h = -beta: treated as collision) or \"culled\" (the "
      "filter proved the row inactive without a solve; h and alpha are lower bounds, the rest unset).");
  pair.def_readonly("h", &PairBarrier::h, "alpha* - beta at psi_D with s_a (the -gamma h term).");
  pair.def_readonly("alpha", &PairBarrier::alpha, "alpha* at psi_D with s_a.");
  pair.def_readonly("alpha_lhs", &PairBarrier::alpha_lhs, "alpha* of the solve that gives the gradients.");
  pair.def_readonly("dhdt", &PairBarrier::dhdt, "Partial dh/dt.");
  pair.def_property_readonly(
      "grad_robot", [](const PairBarrier& p) -> Vector6d { return p.grad_robot; },
      "dh/d pose of the robot primitive (6,).");
  pair.def_property_readonly(
      "grad_obstacle", [](const PairBarrier& p) -> Vector6d { return p.grad_obstacle; },
      "dh/d pose of the obstacle primitive at psi_D (6,).");
  pair.def_readonly("a_v", &PairBarrier::a_v, "Approach speed (m/s).");
  pair.def_readonly("s_a", &PairBarrier::s_a, "Inflation used.");
  pair.def_property_readonly(
      "p_D", [](const PairBarrier& p) -> Eigen::Vector3d { return p.p_D; },
      "Obstacle position used (the mean when k = 0).");
  pair.def_property_readonly(
      "dtheta_D", [](const PairBarrier& p) -> Eigen::Vector3d { return p.dtheta_D; },
      "Orientation offset of psi_D, world frame: R_D = exp([dtheta_D]x) R_mean (danger='pose' modes; else 0).");
  pair.def("__repr__", [](const PairBarrier& p) {
    return "<PairBarrier h=" + Fmt(p.h) + " alpha=" + Fmt(p.alpha) + " dhdt=" + Fmt(p.dhdt) + ">";
  });
  Copyable(pair);

  m.def(
      "evaluate_pair",
      [](const Shape& robot, const PrimitiveState& robot_state, const Shape& obstacle,
         const ObstacleState& obstacle_state, const PairOptions& options) {
        Validate(options.params, "options.params");
        return EvaluatePair(robot, robot_state, obstacle, obstacle_state, options);
      },
      py::arg("robot"), py::arg("robot_state"), py::arg("obstacle"), py::arg("obstacle_state"),
      py::arg("options") = PairOptions{}, R"doc(
The time-varying barrier of one pair: h = alpha*(robot, s_a * obstacle at psi_D) - beta,
its pose gradients and dh/dt. Out-of-range options.params raise ValueError
("options.params.gamma must be finite and > 0, got 0").
)doc");
  m.def(
      "class_k",
      [](double h, const BarrierParams& params, const std::string& mode) {
        Validate(params, "params");
        return ClassK(ParseEnum<ClassKMode>(mode, "mode"), params, h);
      },
      py::arg("h"), py::arg("params") = BarrierParams{}, py::arg("mode") = "linear",
      "The extended class-K function kappa(h) of the row dh/dt >= -kappa(h): mode 'linear' (gamma h), 'quadratic' "
      "(gamma h + gamma2 h^2 for h >= 0) or 'log' (gamma alpha ln(alpha / beta), alpha = h + beta, for h >= 0); "
      "gamma h for h < 0 in every mode (docs/spinning.md).");
  m.def(
      "danger_position",
      [](ArrayLike mu, ArrayLike Sigma, double k, ArrayLike g) -> Eigen::Vector3d {
        return DangerPosition(ToVec3(mu, "mu"), ToMat3(Sigma, "Sigma"), k, ToVec3(g, "g"));
      },
      py::arg("mu"), py::arg("Sigma"), py::arg("k"), py::arg("g"),
      "Noise-aware position p_D = mu + k d / sqrt(d^T Sigma^-1 d), d = -g/|g| (mu if g = 0, k = 0 or Sigma not PD).");
  m.def(
      "approach_speed",
      [](ArrayLike p_r, ArrayLike v_r, ArrayLike p_o, ArrayLike v_o) {
        return ApproachSpeed(ToVec3(p_r, "p_r"), ToVec3(v_r, "v_r"), ToVec3(p_o, "p_o"), ToVec3(v_o, "v_o"));
      },
      py::arg("p_r"), py::arg("v_r"), py::arg("p_o"), py::arg("v_o"),
      "Approach speed a_v = (v_o - v_r)^T (p_r - p_o) / |p_r - p_o| (0 at coincident points).");

  // ---------------------------------------------------------------- safety filter
  py::class_<QpSettings> qp(m, "QpSettings", "Settings of the dense QP solver (docs/qp.md).");
  qp.def(py::init([](double tolerance, int max_iterations, bool warm_start, double dependence_tolerance) {
           QpSettings s;
           s.tolerance = tolerance;
           s.max_iterations = max_iterations;
           s.warm_start = warm_start;
           s.dependence_tolerance = dependence_tolerance;
           return s;
         }),
         py::arg("tolerance") = 1e-9, py::arg("max_iterations") = 0, py::arg("warm_start") = true,
         py::arg("dependence_tolerance") = 1e-10,
         "QpSettings(tolerance=1e-9, max_iterations=0 (automatic), warm_start=True, dependence_tolerance=1e-10).");
  qp.def_readwrite("tolerance", &QpSettings::tolerance, "Feasibility tolerance.");
  qp.def_readwrite("max_iterations", &QpSettings::max_iterations, "Cap on working-set changes; 0: automatic.");
  qp.def_readwrite("warm_start", &QpSettings::warm_start, "Start from the previous active set.");
  qp.def_readwrite("dependence_tolerance", &QpSettings::dependence_tolerance, "Linear-dependence threshold in (0, 1).");
  Copyable(qp);

  py::class_<SafetyFilterConfig> cfg(m, "SafetyFilterConfig", R"doc(
Configuration of the TVCBF-QP: num_inputs, global BarrierParams (an obstacle
may override them), the input set u_min <= u <= u_max (+-inf allowed), the
diagonal weights of W, the dh/dt, danger and inflation modes, the scaling and
QP settings, the relaxation weight rho, and the self-collision rows:
self_pairs, a list of (a, b) robot-primitive indices, one row
h_ab = alpha*(a, b) - self_beta >= ... each with gain self_gamma (None: the
global params' gamma / beta; see self_collision_pairs(model, q) for the
pairs the arm harness uses). Validated by SafetyFilter(...), which raises
ValueError naming the field ("safety_filter.u_min[0] ...").
)doc");
  cfg.def(py::init([](int num_inputs, const BarrierParams& p, ArrayLike u_min, ArrayLike u_max, ArrayLike weights,
                      const std::string& dhdt, const std::string& danger, const std::string& inflation,
                      std::optional<ScalingSettings> scaling, double relaxation_weight, std::optional<QpSettings> qps,
                      const std::vector<std::pair<int, int>>& self_pairs, std::optional<double> self_gamma,
                      std::optional<double> self_beta, bool cull_far_pairs, const std::string& class_k,
                      const std::string& rotation,
                      const std::string& relaxation, const std::string& escape, double escape_horizon,
                      int escape_steps, double escape_speed, double escape_trust, double escape_hysteresis,
                      int escape_max_solves) {
            SafetyFilterConfig c;
            c.class_k = ParseEnum<ClassKMode>(class_k, "class_k");
            c.rotation = ParseEnum<RotationMode>(rotation, "rotation");
            c.num_inputs = num_inputs;
            c.params = p;
            const int n = std::max(num_inputs, 0);
            c.u_min = u_min.is_none() ? Eigen::VectorXd::Constant(n, -kInf) : ToVector(u_min, "u_min");
            c.u_max = u_max.is_none() ? Eigen::VectorXd::Constant(n, kInf) : ToVector(u_max, "u_max");
            if (!weights.is_none()) c.weights = ToVector(weights, "weights");
            c.dhdt = ParseEnum<DhDtMode>(dhdt, "dhdt");
            c.danger = ParseEnum<DangerMode>(danger, "danger");
            c.inflation = ParseEnum<InflationMode>(inflation, "inflation");
            if (scaling) c.scaling = *scaling;
            c.relaxation_weight = relaxation_weight;
            if (qps) c.qp = *qps;
            c.self_pairs = ToSelfPairs(self_pairs);
            c.self_gamma = self_gamma;
            c.self_beta = self_beta;
            c.cull_far_pairs = cull_far_pairs;
            c.relaxation = ParseEnum<RelaxationMode>(relaxation, "relaxation");
            c.escape.mode = ParseEnum<EscapeMode>(escape, "escape");
            c.escape.horizon = escape_horizon;
            c.escape.steps = escape_steps;
            c.escape.speed = escape_speed;
            c.escape.trust = escape_trust;
            c.escape.hysteresis = escape_hysteresis;
            c.escape.max_solves = escape_max_solves;
            return c;
          }),
          py::arg("num_inputs") = 2, py::arg("params") = BarrierParams{}, py::arg("u_min") = py::none(),
          py::arg("u_max") = py::none(), py::arg("weights") = py::none(), py::arg("dhdt") = "analytic",
          py::arg("danger") = "paper", py::arg("inflation") = "right_hand_side", py::arg("scaling") = py::none(),
          py::arg("relaxation_weight") = 1e6, py::arg("qp") = py::none(),
          py::arg("self_pairs") = std::vector<std::pair<int, int>>{}, py::arg("self_gamma") = py::none(),
          py::arg("self_beta") = py::none(), py::arg("cull_far_pairs") = true, py::arg("class_k") = "linear",
          py::arg("rotation") = "full", py::arg("relaxation") = "hard_bounds", py::arg("escape") = "none",
          py::arg("escape_horizon") = EscapeSettings{}.horizon, py::arg("escape_steps") = EscapeSettings{}.steps,
          py::arg("escape_speed") = EscapeSettings{}.speed, py::arg("escape_trust") = EscapeSettings{}.trust,
          py::arg("escape_hysteresis") = EscapeSettings{}.hysteresis,
          py::arg("escape_max_solves") = EscapeSettings{}.max_solves,
          "SafetyFilterConfig(num_inputs=2, params=BarrierParams(), u_min=-inf, u_max=+inf, weights=ones, "
          "dhdt='analytic', danger='paper', inflation='right_hand_side', scaling=ScalingSettings(), "
          "relaxation_weight=1e6, qp=QpSettings(), self_pairs=[], self_gamma=None, self_beta=None, "
          "cull_far_pairs=True, class_k='linear', rotation='full', relaxation='hard_bounds', escape='none', "
          "escape_horizon=1.0, escape_steps=10, escape_speed=inf, escape_trust=0.25, escape_hysteresis=0.05, escape_max_solves=4000) "
          "(escape: docs/safety_filter.md, \"Escape\").");
  cfg.def_readwrite("num_inputs", &SafetyFilterConfig::num_inputs, "Number of inputs m.");
  cfg.def_readwrite("params", &SafetyFilterConfig::params, "Global BarrierParams.");
  EigenProperty(cfg, "u_min", &SafetyFilterConfig::u_min, "u_min", "Lower input bounds (num_inputs,).");
  EigenProperty(cfg, "u_max", &SafetyFilterConfig::u_max, "u_max", "Upper input bounds (num_inputs,).");
  EigenProperty(cfg, "weights", &SafetyFilterConfig::weights, "weights", "Diagonal of W (> 0); empty: all ones.");
  EnumProperty(cfg, "dhdt", &SafetyFilterConfig::dhdt, "\"analytic\", \"finite_difference\" or \"static\".");
  EnumProperty(cfg, "danger", &SafetyFilterConfig::danger, "\"paper\", \"exact\", \"pose\" or \"pose_exact\".");
  EnumProperty(cfg, "inflation", &SafetyFilterConfig::inflation, "\"right_hand_side\" or \"whole_constraint\".");
  EnumProperty(cfg, "class_k", &SafetyFilterConfig::class_k, "\"linear\", \"quadratic\" or \"log\" (the row's kappa, docs/spinning.md).");
  EnumProperty(cfg, "rotation", &SafetyFilterConfig::rotation, "\"full\" or \"clearance\" (the analytic dh/dt's rotational term, docs/spinning.md).");
  cfg.def_readwrite("scaling", &SafetyFilterConfig::scaling, "ScalingSettings.");
  cfg.def_readwrite("relaxation_weight", &SafetyFilterConfig::relaxation_weight, "rho of the slack relaxation.");
  EnumProperty(cfg, "relaxation", &SafetyFilterConfig::relaxation,
               "What an infeasible tick solves: \"hard_bounds\" (slack on the barrier rows, U hard; default), "
               "\"soft_bounds\" (least squared violation over the unit-norm barrier rows and the box rows; the "
               "command may leave U) or \"soft_bounds_clip\" (the same, clipped to U).");
  cfg.def_readwrite("qp", &SafetyFilterConfig::qp, "QpSettings.");
  cfg.def_property(
      "escape", [](const SafetyFilterConfig& c) { return std::string(EnumName(c.escape.mode)); },
      [](SafetyFilterConfig& c, const std::string& v) { c.escape.mode = ParseEnum<EscapeMode>(v, "escape"); },
      "What a relaxed tick does next: \"none\" (the relaxation's command) or \"horizon\" (the best constant "
      "candidate over escape_horizon, blended in through the QP; docs/safety_filter.md, \"Escape\").");
  const auto escape_field = [&cfg](const char* name, auto member, const char* doc) {
    cfg.def_property(
        name, [member](const SafetyFilterConfig& c) { return c.escape.*member; },
        [member](SafetyFilterConfig& c, decltype(EscapeSettings{}.*member) v) { c.escape.*member = v; }, doc);
  };
  escape_field("escape_horizon", &EscapeSettings::horizon, "Horizon T (s) of the escape's rollouts.");
  escape_field("escape_steps", &EscapeSettings::steps, "Steps K of the rollouts, in [1, 100].");
  escape_field("escape_speed", &EscapeSettings::speed, "Largest |u - u0| of a ray candidate (inf: U's boundary).");
  escape_field("escape_trust", &EscapeSettings::trust, "Trust region of the QP blend, relative to |u_c - u0| (0: the candidate).");
  escape_field("escape_hysteresis", &EscapeSettings::hysteresis, "Margin (in h) to replace the incumbent candidate.");
  escape_field("escape_max_solves", &EscapeSettings::max_solves, "Budget of alpha* solves per relaxed tick.");
  cfg.def_property(
      "self_pairs", [](const SafetyFilterConfig& c) { return FromSelfPairs(c.self_pairs); },
      [](SafetyFilterConfig& c, const std::vector<std::pair<int, int>>& pairs) { c.self_pairs = ToSelfPairs(pairs); },
      "Self-collision rows: list of (a, b), indices into robot_shapes, a != b (a copy; assign to change). Empty: "
      "no self rows.");
  cfg.def_readwrite("self_gamma", &SafetyFilterConfig::self_gamma,
                    "gamma of the self rows (finite, > 0); None: params.gamma (the filter's config has it filled in).");
  cfg.def_readwrite("self_beta", &SafetyFilterConfig::self_beta,
                    "beta of the self rows, h = alpha* - self_beta (finite, > 0); None: params.beta.");
  cfg.def_readwrite("cull_far_pairs", &SafetyFilterConfig::cull_far_pairs,
                    "Exact culling of far obstacle pairs (default True): pairs whose row is provably satisfied get no "
                    "alpha* solve and no QP row (status 'culled', h and alpha lower bounds); the command is the "
                    "unculled filter's to the QP tolerance. False: every pair is solved.");
  Copyable(cfg);

  py::class_<ObstacleModel> model(m, "ObstacleModel", R"doc(
One rigid obstacle: primitives `shapes` at poses `poses` (X_OP, in the obstacle
frame; empty: all at the origin) and optional per-obstacle BarrierParams
(None: the filter's global ones). List attributes are copies: assign a new
list to change them.
)doc");
  model.def(py::init([](std::vector<Shape> shapes, std::vector<Pose> poses, std::optional<BarrierParams> p) {
              ObstacleModel o;
              o.shapes = std::move(shapes);
              o.X_OP = std::move(poses);
              o.params = p;
              return o;
            }),
            py::arg("shapes"), py::arg("poses") = std::vector<Pose>{}, py::arg("params") = py::none(),
            "ObstacleModel(shapes, poses=[], params=None).");
  model.def_readwrite("shapes", &ObstacleModel::shapes, "list[Shape].");
  model.def_readwrite("poses", &ObstacleModel::X_OP, "list[Pose] (X_OP), empty or one per shape.");
  model.def_readwrite("params", &ObstacleModel::params, "BarrierParams or None.");
  Copyable(model);

  py::class_<RobotPrimitiveState> rps(m, "RobotPrimitiveState", R"doc(
A robot primitive's state for SafetyFilter.step: pose X_WR, origin velocity
v_WR (for a_v) and its 6 x num_inputs world-aligned Jacobian ([v; w] = J u).
)doc");
  rps.def(py::init([](std::optional<Pose> pose, ArrayLike velocity, ArrayLike jacobian) {
            RobotPrimitiveState r;
            r.state.X_WR = PoseOr(pose);
            if (!velocity.is_none()) r.state.v_WR = ToVec3(velocity, "RobotPrimitiveState.velocity");
            if (!jacobian.is_none()) r.J = ToMatrix(jacobian, "RobotPrimitiveState.jacobian", 6, -1);
            return r;
          }),
          py::arg("pose") = py::none(), py::arg("velocity") = py::none(), py::arg("jacobian") = py::none(),
          "RobotPrimitiveState(pose=Pose(), velocity=[0, 0, 0], jacobian=6 x 0).");
  rps.def_property(
      "pose", [](const RobotPrimitiveState& r) { return r.state.X_WR; },
      [](RobotPrimitiveState& r, const Pose& X) { r.state.X_WR = X; }, "Pose X_WR (a copy; assign to change).");
  rps.def_property(
      "velocity", [](const RobotPrimitiveState& r) -> Eigen::Vector3d { return r.state.v_WR; },
      [](RobotPrimitiveState& r, ArrayLike v) { r.state.v_WR = ToVec3(v, "RobotPrimitiveState.velocity"); },
      "Origin velocity (3,).");
  rps.def_property(
      "jacobian", [](const RobotPrimitiveState& r) -> Eigen::MatrixXd { return r.J; },
      [](RobotPrimitiveState& r, ArrayLike J) { r.J = ToMatrix(J, "RobotPrimitiveState.jacobian", 6, -1); },
      "Jacobian (6, num_inputs).");
  Copyable(rps);
  m.def(
      "planar_robot_states",
      [](const std::vector<ArrayLike>& offsets, ArrayLike position, ArrayLike velocity) {
        std::vector<Eigen::Vector3d> o;
        for (size_t i = 0; i < offsets.size(); ++i) {
          o.push_back(ToVec3OrPlanar(offsets[i], "planar_robot_states.offsets[" + std::to_string(i) + "]"));
        }
        std::vector<RobotPrimitiveState> states;
        PlanarRobotStates(o, ToVec3OrPlanar(position, "planar_robot_states.position"),
                          ToVec3OrPlanar(velocity, "planar_robot_states.velocity"), states);
        return states;
      },
      py::arg("offsets"), py::arg("position"), py::arg("velocity"), R"doc(
The RobotPrimitiveStates of a planar robot (a body translating in the plane,
inputs u = (v_x, v_y)): primitive i at position + offsets[i] (identity
orientation), velocity `velocity`, Jacobian (6, 2) = [e_x e_y; 0]. Each of
offsets[i], position, velocity is (2,) or (3,) (z = 0 when (2,)).
)doc");

  py::class_<SelfPairBarrier> spb(m, "SelfPairBarrier", R"doc(
The barrier of one self-collision pair (a, b) as the filter used it:
h = alpha*(a, b) - self_beta with the pose gradients of alpha* for both
primitives. status "scaling_failed": alpha = 0, h = -self_beta, zero gradients.
)doc");
  spb.def_property_readonly(
      "status",
      [](const SelfPairBarrier& p) { return std::string(p.status == PairStatus::kOk ? "ok" : "scaling_failed"); },
      "\"ok\" or \"scaling_failed\".");
  spb.def_readonly("alpha", &SelfPairBarrier::alpha, "alpha*(primitive a, primitive b).");
  spb.def_readonly("h", &SelfPairBarrier::h, "alpha - self_beta.");
  spb.def_property_readonly(
      "grad_a", [](const SelfPairBarrier& p) -> Vector6d { return p.grad_a; },
      "d alpha*/d pose of primitive a (6,), [d/dp, d/dtheta], world frame.");
  spb.def_property_readonly(
      "grad_b", [](const SelfPairBarrier& p) -> Vector6d { return p.grad_b; }, "d alpha*/d pose of primitive b (6,).");
  spb.def("__repr__", [](const SelfPairBarrier& p) {
    return "<SelfPairBarrier h=" + Fmt(p.h) + " alpha=" + Fmt(p.alpha) + ">";
  });
  Copyable(spb);

  py::class_<FilterOutput> out(m, "FilterOutput", "The result of one SafetyFilter.step (a copy).");
  out.def_property_readonly(
      "status", [](const FilterOutput& o) { return std::string(FilterStatusName(o.status)); },
      "\"ok\", \"relaxed\" (slack relaxation used), \"fallback\" or \"invalid_input\" (u = the fallback command).");
  out.def_property_readonly(
      "u", [](const FilterOutput& o) -> Eigen::VectorXd { return o.u; }, "The command (num_inputs,), finite, in U.");
  out.def_readonly("pairs", &FilterOutput::pairs, "list[PairBarrier], robot primitive major.");
  out.def_readonly("self", &FilterOutput::self, "list[SelfPairBarrier], one per config.self_pairs entry, in order.");
  out.def_property_readonly(
      "active",
      [](const FilterOutput& o) {
        std::vector<bool> a(o.active.begin(), o.active.end());
        return a;
      },
      "Per QP row (num_pairs obstacle rows in `pairs` order, then num_self_pairs self rows): active at the solution.");
  out.def_property_readonly(
      "qp_status", [](const FilterOutput& o) { return std::string(QpStatusName(o.qp_status)); },
      "\"solved\", \"primal_infeasible\", \"max_iterations\", \"numerical_error\", \"non_convex\" or "
      "\"invalid_input\".");
  out.def_readonly("max_slack", &FilterOutput::max_slack, "status 'relaxed': the largest slack.");
  out.def_readonly("num_pairs", &FilterOutput::num_pairs, "Number of obstacle pairs (len(pairs)).");
  out.def_readonly("num_self_pairs", &FilterOutput::num_self_pairs, "Number of self-collision pairs (len(self)).");
  out.def_readonly("num_culled", &FilterOutput::num_culled, "Obstacle pairs culled this tick (status 'culled').");
  out.def_readonly("num_k_without_covariance", &FilterOutput::num_k_without_covariance,
                   "Obstacles with k > 0 but a zero covariance this tick (k has no effect on them; step warns once).");
  out.def_readonly("num_solves", &FilterOutput::num_solves, "QP solves this tick.");
  out.def_readonly("escaped", &FilterOutput::escaped, "escape='horizon', relaxed tick: the command is the escape's.");
  out.def_readonly("escape_candidates", &FilterOutput::escape_candidates, "Escape candidates scored this tick.");
  out.def_readonly("escape_solves", &FilterOutput::escape_solves, "alpha* solves of the escape's rollouts this tick.");
  out.def_readonly("escape_h", &FilterOutput::escape_h, "Predicted worst h along the horizon of the chosen candidate.");
  out.def_readonly("escape_h_relaxed", &FilterOutput::escape_h_relaxed, "The same for the relaxation's command.");
  out.def("__repr__", [](const FilterOutput& o) {
    std::string u;
    for (int i = 0; i < o.u.size(); ++i) u += (i ? ", " : "") + Fmt(o.u[i]);
    return "<FilterOutput status=" + std::string(FilterStatusName(o.status)) + " u=[" + u + "]>";
  });
  Copyable(out);

  py::class_<PySafetyFilter> filter(m, "SafetyFilter", R"doc(
The TVCBF-QP safety filter over every robot primitive x obstacle primitive:

  min (u - u_ref)^T W (u - u_ref)  s.t.  u_min <= u <= u_max,
      grad_robot^T J_i u >= -gamma h_ij - dh_ij/dt,
      (grad_a^T J_a + grad_b^T J_b) u >= -self_gamma h_ab   (config.self_pairs),

with the slack relaxation when infeasible and the fallback command (the point
of U nearest to zero) on failure.
)doc");
  filter.def(py::init<const SafetyFilterConfig&, std::vector<Shape>, std::vector<ObstacleModel>>(), py::arg("config"),
             py::arg("robot_shapes"), py::arg("obstacles"),
             "SafetyFilter(config, robot_shapes, obstacles). A bad configuration raises ValueError naming the field.");
  filter.def(
      "step",
      [](PySafetyFilter& f, const std::vector<RobotPrimitiveState>& robot, const std::vector<ObstacleState>& obstacles,
         ArrayLike u_ref, ArrayLike u_min, ArrayLike u_max) {
        const int n = f.filter.config().num_inputs;
        CheckStepSizes(f.filter, f.num_robot, f.num_obstacles, robot, obstacles);
        const Eigen::VectorXd ur = ToVector(u_ref, "u_ref", n);
        if (u_min.is_none() != u_max.is_none()) {
          throw InputError("u_min and u_max must be given together");
        }
        if (u_min.is_none()) return FilterOutput(f.Checked(f.filter.Step(robot, obstacles, ur)));
        return FilterOutput(f.Checked(
            f.filter.Step(robot, obstacles, ur, ToVector(u_min, "u_min", n), ToVector(u_max, "u_max", n))));
      },
      py::arg("robot"), py::arg("obstacles"), py::arg("u_ref"), py::arg("u_min") = py::none(),
      py::arg("u_max") = py::none(), R"doc(
One control tick: robot = one RobotPrimitiveState per robot shape, obstacles =
one ObstacleState per ObstacleModel, u_ref (num_inputs,); optionally this
tick's input bounds u_min, u_max in place of the configured ones. Wrong sizes
raise ValueError; non-finite values give status "invalid_input" (the C++
contract). Returns a FilterOutput.
)doc");
  filter.def_property_readonly(
      "num_pairs", [](const PySafetyFilter& f) { return f.filter.num_pairs(); },
      "Number of obstacle pairs (robot primitives x obstacle primitives).");
  filter.def_property_readonly(
      "num_self_pairs", [](const PySafetyFilter& f) { return f.filter.num_self_pairs(); },
      "Number of self-collision pairs (len(config.self_pairs)).");
  filter.def_property_readonly(
      "num_rows", [](const PySafetyFilter& f) { return f.filter.num_rows(); },
      "Number of QP barrier rows: num_pairs + num_self_pairs.");
  filter.def_property_readonly(
      "barrier_rows", [](const PySafetyFilter& f) -> Eigen::MatrixXd { return f.filter.barrier_rows(); },
      "The last step's barrier rows C (num_rows, num_inputs), C u >= l: obstacle rows, then self rows.");
  filter.def_property_readonly(
      "barrier_bounds", [](const PySafetyFilter& f) -> Eigen::VectorXd { return f.filter.barrier_bounds(); },
      "The last step's bounds l (num_rows,).");
  filter.def_property_readonly(
      "config", [](const PySafetyFilter& f) { return f.filter.config(); }, "The configuration (a copy).");
  filter.def_property_readonly(
      "fallback_command", [](const PySafetyFilter& f) -> Eigen::VectorXd { return f.filter.fallback_command(); },
      "The fallback command: the point of U nearest to zero.");
  filter.def_property_readonly(
      "output", [](const PySafetyFilter& f) { return f.filter.output(); }, "The last FilterOutput (a copy).");
}

}  // namespace tvcbf::python
