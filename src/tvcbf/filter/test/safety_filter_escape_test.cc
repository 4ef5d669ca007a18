// The escape (SafetyFilterConfig::escape, tvcbf/filter/escape.h): the
// planner against a brute-force reference (every candidate scored over every
// step and pair, no pruning, the prediction written out again here), its
// bounds (cost, budget, candidates in U), the filter's use of it (never
// worse over the horizon than the relaxation's command, culled == unculled)
// and a closed-loop pinch that the one-step filter loses and the escape wins.
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tvcbf/filter/escape.h"
#include "tvcbf/filter/safety_filter.h"

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Pose At(const Eigen::Vector3d& p) { return Pose(p, Eigen::Matrix3d::Identity()); }

RobotPrimitiveState PlanarPrimitive(const Eigen::Vector3d& p) {
  RobotPrimitiveState r;
  r.state.X_WR = At(p);
  r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  r.J(0, 0) = 1;
  r.J(1, 1) = 1;
  return r;
}

// The reference score: min over m = 1..K and every pair of alpha* - beta,
// robot primitives at (p + t J_v u, exp(t J_w u) R), obstacles at
// (p + t v, exp(t w) R) X_OP; a failed solve counts as -beta.
double ReferenceScore(const std::vector<Shape>& robot_shapes, const std::vector<RobotPrimitiveState>& robot,
                      const std::vector<EscapeObstacle>& obstacles, const std::vector<ObstacleState>& states,
                      const std::vector<std::pair<int, int>>& self, double self_beta, const EscapeSettings& s,
                      const Eigen::VectorXd& u) {
  double score = kInf;
  ScalingSettings scaling;
  scaling.compute_gradients = false;
  for (int m = 1; m <= s.steps; ++m) {
    const double t = s.horizon * m / s.steps;
    std::vector<Pose> X_R;
    for (const RobotPrimitiveState& r : robot) {
      const Vector6d twist = r.J * u;
      X_R.emplace_back(r.state.X_WR.translation() + t * twist.head<3>(),
                       ExpSO3(t * twist.tail<3>()) * r.state.X_WR.rotation());
    }
    for (size_t i = 0; i < robot.size(); ++i) {
      for (size_t j = 0; j < obstacles.size(); ++j) {
        const Pose X_WO(states[j].X_WO.translation() + t * states[j].v_WO,
                        ExpSO3(t * states[j].w_WO) * states[j].X_WO.rotation());
        for (size_t q = 0; q < obstacles[j].shapes.size(); ++q) {
          const ScalingResult r = ComputeScaling(robot_shapes[i], X_R[i], obstacles[j].shapes[q], X_WO * obstacles[j].X_OP[q], scaling);
          score = std::min(score, r.ok() ? r.alpha - obstacles[j].beta : -obstacles[j].beta);
        }
      }
    }
    for (const auto& [a, b] : self) {
      const ScalingResult r = ComputeScaling(robot_shapes[a], X_R[a], robot_shapes[b], X_R[b], scaling);
      score = std::min(score, r.ok() ? r.alpha - self_beta : -self_beta);
    }
  }
  return score;
}

struct Scene {
  int n = 2;
  std::vector<Shape> robot_shapes;
  std::vector<RobotPrimitiveState> robot;
  std::vector<EscapeObstacle> obstacles;
  std::vector<ObstacleState> states;
  std::vector<std::pair<int, int>> self;
  Eigen::VectorXd u_min, u_max, u_relaxed;
};

// Obstacles (spheres, boxes, capsules, some of two primitives) around the
// robot, moving towards it; planar (n = 2) or a 3-primitive chain with
// random Jacobians (n = 3 or 7) and one self pair.
Scene RandomScene(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> N;
  const auto unit = [&] { return Eigen::Vector3d(N(rng), N(rng), n == 2 ? 0.0 : N(rng)).normalized(); };
  const auto rotation = [&] {
    return Eigen::Quaterniond(N(rng), N(rng), N(rng), N(rng)).normalized().toRotationMatrix();
  };
  Scene s;
  s.n = n;
  if (n == 2) {
    s.robot_shapes = {Shape::Sphere(0.4)};
    s.robot = {PlanarPrimitive(Eigen::Vector3d::Zero())};
  } else {
    s.robot_shapes = {Shape::Capsule(0.1, 0.4), Shape::Box({0.2, 0.3, 0.2}), Shape::Sphere(0.15)};
    for (int i = 0; i < 3; ++i) {
      RobotPrimitiveState r;
      r.state.X_WR = Pose(Eigen::Vector3d(0, 0, 0.5 * i), rotation());
      r.J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n);
      for (int c = 0; c <= std::min(n - 1, 2 * i + 1); ++c) {
        r.J.col(c) << 0.3 * N(rng), 0.3 * N(rng), 0.3 * N(rng), 0.5 * N(rng), 0.5 * N(rng), 0.5 * N(rng);
      }
      s.robot.push_back(r);
    }
    s.self = {{0, 2}};
  }
  const int num_obstacles = 2 + static_cast<int>(rng() % 3);
  for (int j = 0; j < num_obstacles; ++j) {
    EscapeObstacle o;
    const int kind = static_cast<int>(rng() % 3);
    o.shapes = {kind == 0 ? Shape::Sphere(0.3 + 0.3 * std::abs(U(rng)))
                          : kind == 1 ? Shape::Box({0.3, 0.6, 0.4}) : Shape::Capsule(0.2, 0.8)};
    o.X_OP = {Pose()};
    if (rng() % 2) {
      o.shapes.push_back(Shape::Sphere(0.25));
      o.X_OP.push_back(Pose(Eigen::Vector3d(0.5, 0, 0), rotation()));
    }
    o.beta = 1.0 + 0.05 * std::abs(U(rng));
    ObstacleState st;
    const Eigen::Vector3d d = unit();
    st.X_WO = Pose(2.5 * d, n == 2 ? Eigen::Matrix3d::Identity() : rotation());
    st.v_WO = -(1.5 + std::abs(U(rng))) * d + 0.3 * unit();
    st.w_WO = n == 2 ? Eigen::Vector3d(0, 0, U(rng)) : Eigen::Vector3d(U(rng), U(rng), U(rng));
    s.obstacles.push_back(o);
    s.states.push_back(st);
  }
  s.u_min = -Eigen::VectorXd::Constant(n, 1.5);
  s.u_max = Eigen::VectorXd::Constant(n, 2.0);
  if (rng() % 3 == 0) s.u_min[0] = -kInf;  // a ray with s = inf without a finite speed
  s.u_relaxed = Eigen::VectorXd(n);
  for (int c = 0; c < n; ++c) s.u_relaxed[c] = 1.2 * U(rng);
  return s;
}

// The planner's choice is the reference's argmax (first strict maximum), its
// scores the reference's, bit for bit: pruning changes neither.
TEST(EscapePlanner, MatchesBruteForceReference) {
  std::mt19937 rng(11);
  int escapes = 0, pruned = 0, kept_safe = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = trial % 3 == 0 ? 2 : trial % 3 == 1 ? 3 : 7;
    const Scene s = RandomScene(rng, n);
    EscapeSettings es;
    es.mode = EscapeMode::kHorizon;
    es.horizon = 0.8;
    es.steps = 6;
    es.speed = trial % 2 ? 1.7 : kInf;
    es.max_solves = 1000000;
    es.hysteresis = trial % 4 < 2 ? 0.0 : 0.05;
    EscapePlanner planner(n, es, s.robot_shapes, s.obstacles, s.self, 1.05, ScalingSettings{});
    const Eigen::MatrixXd C = Eigen::MatrixXd::Random(3, n);
    const Eigen::VectorXd l = Eigen::VectorXd::Constant(3, 5.0);  // all violated: the ascent ray exists
    const int best = planner.Plan(s.robot, s.states, s.u_relaxed, C, l, 3, s.u_min, s.u_max);
    ASSERT_GE(planner.num_generated(), 3);
    ASSERT_LE(planner.num_generated(), EscapePlanner::MaxCandidates(n));
    int ref_best = 0;
    double ref_score = -kInf, bar = -kInf;
    std::vector<double> scores;
    int pairs = 0;
    for (const auto& o : s.obstacles) pairs += static_cast<int>(o.shapes.size());
    pairs = pairs * static_cast<int>(s.robot.size()) + static_cast<int>(s.self.size());
    for (int c = 0; c < planner.num_generated(); ++c) {
      const Eigen::VectorXd u = planner.candidate(c);
      // Every candidate lies in U; the rays end on U's boundary or at |u - u0| = speed.
      EXPECT_TRUE((u.array() >= s.u_min.array()).all() && (u.array() <= s.u_max.array()).all()) << trial << " " << c;
      if (c >= 2) {
        const double r = (u - planner.origin()).norm();
        const bool on_boundary = ((u - s.u_min).cwiseAbs().minCoeff() < 1e-12) || ((u - s.u_max).cwiseAbs().minCoeff() < 1e-12);
        EXPECT_TRUE(on_boundary || std::abs(r - es.speed) < 1e-9) << trial << " " << c;
      }
      const double v = ReferenceScore(s.robot_shapes, s.robot, s.obstacles, s.states, s.self, 1.05, es, u);
      scores.push_back(v);
      if (c == 0) {
        EXPECT_NEAR(planner.relaxed_score(), v, 1e-10) << trial;
        ref_score = v;
        bar = v + es.hysteresis;  // the incumbent's margin
      } else if (v > bar) {
        ref_score = bar = v;
        ref_best = c;
      }
    }
    if (scores[0] >= 0) {  // the relaxed command is predicted safe: kept, nothing else scored
      ref_best = 0;
      ref_score = scores[0];
    }
    // The same choice, up to ties within rounding (the prediction is
    // computed in a different order here).
    if (best != ref_best) {
      EXPECT_NEAR(scores[best], ref_score, 1e-10) << trial;
    }
    EXPECT_NEAR(planner.best_score(), ref_score, 1e-10) << trial;
    EXPECT_EQ(planner.best(), planner.candidate(best));
    // Cost bound: candidates x steps x pairs solves at most.
    EXPECT_LE(planner.solves(), planner.num_generated() * es.steps * pairs) << trial;
    pruned += scores[0] < 0 && planner.solves() < planner.num_generated() * es.steps * pairs;
    escapes += best != 0;
    kept_safe += scores[0] >= 0;
  }
  EXPECT_GT(escapes, 10);  // the scenes exercise the choice,
  EXPECT_GT(pruned, 10);   // and the pruning,
  EXPECT_GT(kept_safe, 3);  // and the relaxed command predicted safe
}

TEST(EscapePlanner, BudgetBoundsTheSolves) {
  std::mt19937 rng(5);
  for (int budget : {1, 7, 40, 300}) {
    const Scene s = RandomScene(rng, 2);
    EscapeSettings es;
    es.mode = EscapeMode::kHorizon;
    es.max_solves = budget;
    EscapePlanner planner(2, es, s.robot_shapes, s.obstacles, s.self, 1.05, ScalingSettings{});
    const Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, 2);
    const Eigen::VectorXd l = Eigen::VectorXd::Zero(1);
    const int best = planner.Plan(s.robot, s.states, s.u_relaxed, C, l, 1, s.u_min, s.u_max);
    EXPECT_LE(planner.solves(), budget);
    EXPECT_GE(best, 0);
    EXPECT_TRUE(planner.best().allFinite());
    // A candidate chosen under a budget was fully scored: its score is the reference's.
    if (best != 0) {
      EXPECT_NEAR(planner.best_score(),
                  ReferenceScore(s.robot_shapes, s.robot, s.obstacles, s.states, s.self, 1.05, es, planner.best()), 1e-10);
    }
  }
}

// Review findings: an incumbent the budget could not score is never kept;
// the axis rays survive rounding (cos(pi / 2) != 0).
TEST(EscapePlanner, BudgetSpentOnTheIncumbentMeansNoEscape) {
  std::mt19937 rng(8);
  const Scene s = RandomScene(rng, 2);
  EscapeSettings es;
  es.mode = EscapeMode::kHorizon;
  es.max_solves = 1;
  EscapePlanner planner(2, es, s.robot_shapes, s.obstacles, s.self, 1.05, ScalingSettings{});
  const Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, 2);
  const Eigen::VectorXd l = Eigen::VectorXd::Zero(1);
  const Eigen::VectorXd previous = Eigen::Vector2d(1.0, 0.5);
  std::vector<RobotPrimitiveState> near = s.robot;  // every pair needs a solve at the first step
  for (auto& st : const_cast<std::vector<ObstacleState>&>(s.states)) st.X_WO.translation() = 1.2 * st.X_WO.translation().normalized();
  const int best = planner.Plan(near, s.states, s.u_relaxed, C, l, 1, s.u_min, s.u_max, &previous);
  EXPECT_EQ(best, planner.relaxed_index());
  EXPECT_EQ(planner.best(), s.u_relaxed);
}

TEST(EscapePlanner, AxisRaysSurviveRounding) {
  std::mt19937 rng(9);
  Scene s = RandomScene(rng, 2);
  EscapeSettings es;
  es.mode = EscapeMode::kHorizon;
  EscapePlanner planner(2, es, s.robot_shapes, s.obstacles, s.self, 1.05, ScalingSettings{});
  const Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, 2);
  const Eigen::VectorXd l = Eigen::VectorXd::Zero(1);
  const Eigen::Vector2d lo(0, -1), hi(1, 1);  // u0 = 0 on the boundary of U
  planner.Plan(s.robot, s.states, Eigen::Vector2d(0.5, 0), C, l, 1, lo, hi);
  bool down = false, up = false;
  for (int c = 0; c < planner.num_generated(); ++c) {
    down |= planner.candidate(c).isApprox(Eigen::Vector2d(0, -1));
    up |= planner.candidate(c).isApprox(Eigen::Vector2d(0, 1));
  }
  EXPECT_TRUE(down);
  EXPECT_TRUE(up);
}

TEST(EscapePlanner, ValidatesSettings) {
  const auto expect_error = [](EscapeSettings s, const std::string& field) {
    try {
      Validate(s, "controller");
      ADD_FAILURE() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  EscapeSettings s;
  s.horizon = 0;
  expect_error(s, "controller.escape_horizon");
  s = {};
  s.horizon = kInf;
  expect_error(s, "controller.escape_horizon");
  s = {};
  s.steps = 0;
  expect_error(s, "controller.escape_steps");
  s = {};
  s.steps = 101;
  expect_error(s, "controller.escape_steps");
  s = {};
  s.speed = std::nan("");
  expect_error(s, "controller.escape_speed");
  s = {};
  s.speed = -1;
  expect_error(s, "controller.escape_speed");
  s = {};
  s.trust = -0.1;
  expect_error(s, "controller.escape_trust");
  s = {};
  s.hysteresis = -1;
  expect_error(s, "controller.escape_hysteresis");
  s = {};
  s.max_solves = 0;
  expect_error(s, "controller.escape_max_solves");
  s = {};
  s.mode = static_cast<EscapeMode>(9);
  expect_error(s, "controller.escape");
}

// ------------------------------------------------------------------ the filter

struct Pinch {
  std::vector<Eigen::Vector3d> p, v;
};

// Three spheres converging on the robot from 0, 120 and 240 degrees,
// arriving together: the one-step QP becomes infeasible (even with U = R^2)
// once they are close, but the gaps between them stay open long enough to
// leave through one (each sphere is faster than the robot).
Pinch ThreeSided() {
  Pinch k;
  for (double a : {0.0, 2 * M_PI / 3, 4 * M_PI / 3}) {
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
    k.p.push_back(4.0 * d);
    k.v.push_back(-3.0 * d);
  }
  return k;
}

SafetyFilter PinchFilter(EscapeMode mode, bool cull, double bound, double trust = 0.25,
                         RelaxationMode relaxation = RelaxationMode::kHardBounds, double k = 0, int num = 3) {
  SafetyFilterConfig c;
  c.num_inputs = 2;
  c.u_min = Eigen::Vector2d::Constant(-bound);
  c.u_max = Eigen::Vector2d::Constant(bound);
  c.params.gamma = 1;
  c.params.beta = 1.03;
  c.cull_far_pairs = cull;
  c.relaxation = relaxation;
  c.escape.mode = mode;
  c.escape.trust = trust;
  if (!std::isfinite(bound)) c.escape.speed = 4;
  c.params.k = k;
  std::vector<ObstacleModel> obs(static_cast<size_t>(num));
  for (auto& o : obs) o.shapes = {Shape::Sphere(0.6)};
  return SafetyFilter(c, {Shape::Sphere(0.4)}, obs);
}

struct LoopResult {
  double min_distance = kInf;
  int relaxed = 0, escaped = 0, culled_on_escape = 0, culled = 0;
  std::vector<Eigen::VectorXd> commands;
};

// The kinematic loop: 10 ms ticks, true obstacle states, 1 ms collision checks.
LoopResult RunPinch(SafetyFilter& f, const Pinch& k, double seconds, const Eigen::Vector2d& u_ref) {
  LoopResult r;
  std::vector<RobotPrimitiveState> robot = {PlanarPrimitive(Eigen::Vector3d::Zero())};
  std::vector<ObstacleState> obs(k.p.size());
  const double dt = 0.01;
  for (int tick = 0; tick * dt < seconds; ++tick) {
    const double t = tick * dt;
    for (size_t j = 0; j < obs.size(); ++j) {
      obs[j].X_WO = At(k.p[j] + t * k.v[j]);
      obs[j].v_WO = k.v[j];
      obs[j].Sigma_p = 0.01 * Eigen::Matrix3d::Identity();
    }
    const FilterOutput& out = f.Step(robot, obs, u_ref);
    EXPECT_TRUE(out.u.allFinite());
    r.relaxed += out.status == FilterStatus::kRelaxed;
    r.escaped += out.escaped;
    r.culled += out.num_culled;
    if (out.escape_candidates > 0) r.culled_on_escape += out.num_culled;
    if (out.escaped) {
      EXPECT_EQ(out.status, FilterStatus::kRelaxed);
      // Better over the horizon than the relaxed command by the margin (first
      // escape), or within the margin of it (a continuing escape, the incumbent).
      EXPECT_GE(out.escape_h + f.config().escape.hysteresis, out.escape_h_relaxed);
    }
    r.commands.push_back(out.u);
    for (int s = 1; s <= 10; ++s) {
      robot[0].state.X_WR.translation().head<2>() += 0.001 * out.u;
      robot[0].state.v_WR.head<2>() = out.u;
      const double ts = t + 0.001 * s;
      for (size_t j = 0; j < obs.size(); ++j) {
        const double d = (robot[0].state.X_WR.translation() - (k.p[j] + ts * k.v[j])).norm() - 1.0;
        r.min_distance = std::min(r.min_distance, d);
      }
    }
  }
  return r;
}

// The one-step filter is squeezed between the three spheres and collides;
// the escape leaves through the open side.
TEST(SafetyFilterEscape, ThreeSidedPinch) {
  for (double bound : {2.0, kInf}) {
    SafetyFilter none = PinchFilter(EscapeMode::kNone, true, bound);
    SafetyFilter esc = PinchFilter(EscapeMode::kHorizon, true, bound);
    const LoopResult a = RunPinch(none, ThreeSided(), 2.5, Eigen::Vector2d(0.5, 0));
    const LoopResult b = RunPinch(esc, ThreeSided(), 2.5, Eigen::Vector2d(0.5, 0));
    EXPECT_LT(a.min_distance, 0) << "bound " << bound;  // the pinch defeats the one-step filter
    EXPECT_GT(a.relaxed, 0);
    EXPECT_EQ(a.escaped, 0);
    EXPECT_GT(b.escaped, 0) << "bound " << bound;
    EXPECT_GT(b.min_distance, 0) << "bound " << bound;
  }
}

// The same commands with and without culling (the escape evaluates every
// tentatively dropped row first), in every relaxation mode and trust.
TEST(SafetyFilterEscape, CulledMatchesUnculled) {
  for (RelaxationMode mode : {RelaxationMode::kHardBounds, RelaxationMode::kSoftBounds, RelaxationMode::kSoftBoundsClip}) {
    for (double trust : {0.0, 0.25}) {
      for (double k : {0.0, 1.0}) {
      // k = 1 and a fourth, far and slow sphere: culled on the relaxed ticks,
      // so the tentative rows and the psi_D offsets of culled pairs are exercised.
      Pinch pinch = ThreeSided();
      pinch.p.push_back(Eigen::Vector3d(12, -9, 0));
      pinch.v.push_back(Eigen::Vector3d(0.1, 0, 0));
      SafetyFilter culled = PinchFilter(EscapeMode::kHorizon, true, 2.0, trust, mode, k, 4);
      SafetyFilter full = PinchFilter(EscapeMode::kHorizon, false, 2.0, trust, mode, k, 4);
      const LoopResult a = RunPinch(culled, pinch, 1.2, Eigen::Vector2d(0.5, 0));
      const LoopResult b = RunPinch(full, pinch, 1.2, Eigen::Vector2d(0.5, 0));
      EXPECT_GT(a.culled, 0) << EnumName(mode);
      if (k > 0 || mode != RelaxationMode::kHardBounds) {
        // Every culled pair evaluated before the escape: for its psi_D offset
        // (k > 0), or because the soft modes drop rows only tentatively.
        EXPECT_EQ(a.culled_on_escape, 0) << EnumName(mode);
      } else {
        EXPECT_GT(a.culled_on_escape, 0) << EnumName(mode);  // dropped outright: stays culled on the escape's ticks
      }
      ASSERT_EQ(a.commands.size(), b.commands.size());
      EXPECT_GT(a.escaped, 0);
      EXPECT_EQ(a.escaped, b.escaped);
      for (size_t i = 0; i < a.commands.size(); ++i) {
        EXPECT_LT((a.commands[i] - b.commands[i]).norm(), 1e-6) << EnumName(mode) << " trust " << trust << " tick " << i;
      }
      }
    }
  }
}

// With the blend (trust 0.25) a later invalid input still gets the stop command.
TEST(SafetyFilterEscape, FallbackAfterABlendIsStop) {
  SafetyFilter f = PinchFilter(EscapeMode::kHorizon, true, 2.0, 0.25);
  std::vector<RobotPrimitiveState> robot = {PlanarPrimitive(Eigen::Vector3d::Zero())};
  std::vector<ObstacleState> obs(3);
  const Pinch k = ThreeSided();
  for (size_t j = 0; j < 3; ++j) {
    obs[j].X_WO = At(0.45 * k.p[j]);
    obs[j].v_WO = k.v[j];
  }
  ASSERT_TRUE(f.Step(robot, obs, Eigen::Vector2d(0.5, 0)).escaped);
  ASSERT_GE(f.output().num_solves, 2);  // the blend's QP ran
  obs[1].v_WO.x() = std::numeric_limits<double>::infinity();
  const FilterOutput& o = f.Step(robot, obs, Eigen::Vector2d(0.5, 0));
  EXPECT_EQ(o.status, FilterStatus::kInvalidInput);
  EXPECT_EQ(o.u, Eigen::Vector2d::Zero());
}

// Feasible ticks never plan; the escape's blend with trust 0 is the candidate itself.
TEST(SafetyFilterEscape, OnlyRelaxedTicksPlan) {
  SafetyFilter f = PinchFilter(EscapeMode::kHorizon, true, 2.0, 0.0);
  std::vector<RobotPrimitiveState> robot = {PlanarPrimitive(Eigen::Vector3d::Zero())};
  std::vector<ObstacleState> obs(3);
  const Pinch k = ThreeSided();
  for (size_t j = 0; j < 3; ++j) {
    obs[j].X_WO = At(3 * k.p[j]);  // far away: feasible
    obs[j].v_WO = k.v[j];
  }
  const FilterOutput& out = f.Step(robot, obs, Eigen::Vector2d(0.5, 0));
  EXPECT_EQ(out.status, FilterStatus::kOk);
  EXPECT_EQ(out.escape_candidates, 0);
  EXPECT_FALSE(out.escaped);
  for (size_t j = 0; j < 3; ++j) obs[j].X_WO = At(0.45 * k.p[j]);  // converging, 1.8 m away
  const FilterOutput& o2 = f.Step(robot, obs, Eigen::Vector2d(0.5, 0));
  ASSERT_EQ(o2.status, FilterStatus::kRelaxed);
  EXPECT_GT(o2.escape_candidates, 0);
  ASSERT_TRUE(o2.escaped);
  EXPECT_GT(o2.escape_solves, 0);
  // trust 0: the command is a candidate on U's boundary.
  EXPECT_NEAR(o2.u.cwiseAbs().maxCoeff(), 2.0, 1e-12);
  // The fallback stays the point of U nearest to zero (not of the blend's trust box).
  EXPECT_EQ(f.fallback_command(), Eigen::Vector2d::Zero());
  // max_slack is the largest violation at the command.
  double viol = 0;
  for (int r = 0; r < f.num_rows(); ++r) viol = std::max(viol, f.barrier_bounds()[r] - f.barrier_rows().row(r).dot(o2.u));
  EXPECT_NEAR(o2.max_slack, viol, 1e-12);
  std::vector<ObstacleState> bad = obs;
  bad[0].Sigma_p(0, 0) = std::nan("");
  const FilterOutput& o3 = f.Step(robot, bad, Eigen::Vector2d(0.5, 0));
  EXPECT_EQ(o3.status, FilterStatus::kInvalidInput);
  EXPECT_EQ(o3.u, Eigen::Vector2d::Zero());
}

TEST(SafetyFilterEscape, UnboundedInputsNeedASpeed) {
  SafetyFilterConfig c;
  c.escape.mode = EscapeMode::kHorizon;  // U = R^2 by default
  c.u_min = Eigen::Vector2d::Constant(-kInf);
  c.u_max = Eigen::Vector2d::Constant(kInf);
  ObstacleModel o;
  o.shapes = {Shape::Sphere(1)};
  try {
    SafetyFilter f(c, {Shape::Sphere(0.5)}, {o});
    ADD_FAILURE() << "accepted an unbounded U without escape_speed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("safety_filter.escape_speed"), std::string::npos) << e.what();
  }
  c.escape.speed = 3;
  EXPECT_NO_THROW(SafetyFilter(c, {Shape::Sphere(0.5)}, {o}));
}

}  // namespace
}  // namespace tvcbf
