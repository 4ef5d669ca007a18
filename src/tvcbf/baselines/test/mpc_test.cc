// Tests of the MPC baseline (tvcbf/baselines/mpc.h, docs/baselines.md):
// the condensed QP against an independent construction (prediction matrix,
// normal equations solved by LDLT, rows rebuilt from the linearisation
// points), KKT conditions of a tick's QP, closed loops (a static sphere in the
// way, the paper's moving rectangle), the fallbacks, settings validation and
// allocation-freedom of Step (global operator new counted, alloc_counter.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "alloc_counter.h"
#include "expect_invalid.h"
#include "tvcbf/baselines/mpc.h"

namespace tvcbf::baselines {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector3d P3(double x, double y) { return Eigen::Vector3d(x, y, 0.0); }

MpcObstacle Obstacle(double x, double y, double vx = 0, double vy = 0) {
  MpcObstacle o;
  o.p = P3(x, y);
  o.v = P3(vx, vy);
  return o;
}

// Prediction matrix B (2N x 2N): stacked p_1..p_N = P0 + B u, built entry by
// entry from p_k = p_0 + dt sum_{i<k} u_i (independent of the closed form of
// H in mpc.cc).
Eigen::MatrixXd PredictionMatrix(int N, double dt) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  for (int k = 1; k <= N; ++k) {
    for (int i = 0; i < k; ++i) {
      B(2 * (k - 1), 2 * i) = dt;
      B(2 * (k - 1) + 1, 2 * i + 1) = dt;
    }
  }
  return B;
}

// Unconstrained minimiser of sum_k wt |p_k - goal|^2 + we |u|^2 (LDLT of the
// normal equations).
Eigen::VectorXd UnconstrainedInputs(const MpcSettings& s, int N, const Eigen::Vector2d& p0,
                                    const Eigen::Vector2d& goal) {
  const Eigen::MatrixXd B = PredictionMatrix(N, s.step);
  Eigen::VectorXd d(2 * N);  // goal - p0, stacked
  for (int k = 0; k < N; ++k) d.segment<2>(2 * k) = goal - p0;
  const Eigen::MatrixXd A = s.w_target * B.transpose() * B + s.w_effort * Eigen::MatrixXd::Identity(2 * N, 2 * N);
  const Eigen::VectorXd b = s.w_target * B.transpose() * d;
  return A.ldlt().solve(b);
}

// Cost of the documented formulation at (u, s).
double Cost(const MpcSettings& st, int N, const Eigen::Vector2d& p0, const Eigen::Vector2d& goal,
            const Eigen::VectorXd& z) {
  double c = 0;
  Eigen::Vector2d p = p0;
  for (int k = 0; k < N; ++k) {
    c += st.w_effort * z.segment<2>(2 * k).squaredNorm();
    p += st.step * z.segment<2>(2 * k);
    c += st.w_target * (p - goal).squaredNorm();
  }
  c += st.w_avoid * z.tail(z.size() - 2 * N).squaredNorm();
  return c;
}

// Distance from the robot disc (radius r) to the axis-aligned box with centre
// c and half extents h (negative: overlap depth only approximately, 0 inside).
double DiscBoxDistance(const Eigen::Vector2d& p, double r, const Eigen::Vector2d& c, const Eigen::Vector2d& h) {
  const Eigen::Vector2d q = ((p - c).cwiseAbs() - h).cwiseMax(0.0);
  return q.norm() - r;
}

struct ClosedLoop {
  double min_clearance = kInf;      // sphere-sphere, true positions
  double min_box_clearance = kInf;  // robot disc vs the rectangle (if any)
  double max_abs_dy = 0;            // max |y - y_start|
  double time_to_goal = kInf;
  double max_slack = 0;
  int fallbacks = 0;
};

// 10 ms ticks, p += 0.01 u, obstacle moving exactly as estimated.
ClosedLoop Simulate(PlanarMpc& mpc, Eigen::Vector2d p, const Eigen::Vector2d& goal, MpcObstacle obstacle,
                    double t_end, double r_robot, const Eigen::Vector2d* box_half = nullptr) {
  ClosedLoop out;
  const double tick = 0.01, y0 = p.y();
  std::vector<MpcObstacle> obs{obstacle};
  for (int it = 0; it * tick < t_end; ++it) {
    const MpcOutput& o = mpc.Step(P3(p.x(), p.y()), P3(goal.x(), goal.y()), obs);
    if (o.status != MpcStatus::kOk) ++out.fallbacks;
    out.max_slack = std::max(out.max_slack, o.max_slack);
    EXPECT_TRUE(o.u.allFinite());
    p += tick * o.u;
    obs[0].p += tick * obs[0].v;
    const Eigen::Vector2d c = obs[0].p.head<2>();
    out.min_clearance = std::min(out.min_clearance, (p - c).norm() - (r_robot + mpc.settings().d_obs));
    if (box_half) out.min_box_clearance = std::min(out.min_box_clearance, DiscBoxDistance(p, r_robot, c, *box_half));
    out.max_abs_dy = std::max(out.max_abs_dy, std::abs(p.y() - y0));
    if ((p - goal).norm() < 0.05) {
      out.time_to_goal = (it + 1) * tick;
      break;
    }
  }
  return out;
}

const Eigen::Vector2d kUmin(-1, -1), kUmax(1, 1);

TEST(Mpc, StatusNames) {
  EXPECT_EQ(MpcStatusName(MpcStatus::kOk), "ok");
  EXPECT_EQ(MpcStatusName(MpcStatus::kFallback), "fallback");
  EXPECT_EQ(MpcStatusName(MpcStatus::kInvalidInput), "invalid_input");
}

TEST(Mpc, DefaultsGiveThirtyKnots) {
  PlanarMpc mpc(MpcSettings{}, 0.5, 1, kUmin, kUmax);
  EXPECT_EQ(mpc.num_knots(), 30);
  EXPECT_EQ(mpc.num_obstacles(), 1);
  EXPECT_EQ(mpc.qp_hessian().rows(), 2 * 30 + 30);
  EXPECT_EQ(mpc.qp_constraints().rows(), 30);
}

TEST(Mpc, FarGoalGoesStraightAtTheInputLimit) {
  PlanarMpc mpc(MpcSettings{}, 0.5, 0, kUmin, kUmax);
  const int N = mpc.num_knots();
  const double dt = mpc.settings().step;
  const Eigen::Vector2d p0(1.0, -2.0);
  struct Case {
    Eigen::Vector2d goal, u;
  };
  for (const Case& c : {Case{{61.0, -2.0}, {1.0, 0.0}}, Case{{61.0, 58.0}, {1.0, 1.0}},
                        Case{{-59.0, 58.0}, {-1.0, 1.0}}}) {
    const MpcOutput& o = mpc.Step(P3(p0.x(), p0.y()), P3(c.goal.x(), c.goal.y()), {});
    ASSERT_EQ(o.status, MpcStatus::kOk);
    EXPECT_NEAR((o.u - c.u).norm(), 0.0, 1e-9) << o.u.transpose();
    EXPECT_EQ(o.num_avoidance_rows, 0);
    EXPECT_EQ(o.min_signed_distance, kInf);
    for (int k = 1; k <= N; ++k) {
      EXPECT_NEAR((mpc.planned_positions().col(k - 1) - (p0 + k * dt * c.u)).norm(), 0.0, 1e-9) << "knot " << k;
    }
  }
}

TEST(Mpc, NearGoalMatchesUnconstrainedCondensedSolution) {
  MpcSettings s;
  PlanarMpc mpc(s, 0.5, 0, kUmin, kUmax);
  const int N = mpc.num_knots();
  const Eigen::Vector2d p0(1.0, 2.0), goal(1.3, 1.8);
  const Eigen::VectorXd u_ref = UnconstrainedInputs(s, N, p0, goal);
  ASSERT_LT(u_ref.cwiseAbs().maxCoeff(), 0.9) << "bounds must be inactive for this check";
  ASSERT_GT(u_ref.head<2>().norm(), 0.1);
  const MpcOutput& o = mpc.Step(P3(p0.x(), p0.y()), P3(goal.x(), goal.y()), {});
  ASSERT_EQ(o.status, MpcStatus::kOk);
  EXPECT_NEAR((o.u - u_ref.head<2>()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((mpc.qp_result().x - u_ref).cwiseAbs().maxCoeff(), 0.0, 1e-9);
  const Eigen::MatrixXd B = PredictionMatrix(N, s.step);
  const Eigen::VectorXd p = B * u_ref;
  for (int k = 0; k < N; ++k) {
    EXPECT_NEAR((mpc.planned_positions().col(k) - (p0 + p.segment<2>(2 * k))).norm(), 0.0, 1e-9);
  }
  // The QP objective is the documented cost up to the constant
  // sum_k wt |p0 - goal|^2.
  const double c0 = N * s.w_target * (p0 - goal).squaredNorm();
  EXPECT_NEAR(mpc.qp_result().objective + c0, Cost(s, N, p0, goal, mpc.qp_result().x), 1e-12);
}

TEST(Mpc, OtherHorizonAndWeights) {
  MpcSettings s;
  s.horizon = 1.0;
  s.step = 0.1;
  s.w_target = 2.0;
  s.w_effort = 0.5;
  PlanarMpc mpc(s, 0.3, 0, Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5));
  ASSERT_EQ(mpc.num_knots(), 10);
  const Eigen::Vector2d p0(0, 0), goal(-0.7, 0.4);
  const Eigen::VectorXd u_ref = UnconstrainedInputs(s, 10, p0, goal);
  ASSERT_LT(u_ref.cwiseAbs().maxCoeff(), 4.0);
  const MpcOutput& o = mpc.Step(P3(0, 0), P3(goal.x(), goal.y()), {});
  ASSERT_EQ(o.status, MpcStatus::kOk);
  EXPECT_NEAR((mpc.qp_result().x - u_ref).cwiseAbs().maxCoeff(), 0.0, 1e-9);
}

TEST(Mpc, ObstacleOutsideRiskZoneDoesNotConstrain) {
  PlanarMpc free_mpc(MpcSettings{}, 0.5, 0, kUmin, kUmax);
  PlanarMpc mpc(MpcSettings{}, 0.5, 1, kUmin, kUmax);
  // Robot at (0, 0) heading to (20, 0) at 1 m/s: the plan reaches x = 1.5;
  // the obstacle sphere (radius 1.5) at y = 3.6 is 3.6 - 2.0 = 1.6 > d_risk
  // from every point of the path.
  const std::vector<MpcObstacle> obs{Obstacle(1.0, 3.6)};
  for (int t = 0; t < 3; ++t) {
    const MpcOutput& a = free_mpc.Step(P3(0.01 * t, 0), P3(20, 0), {});
    const MpcOutput& b = mpc.Step(P3(0.01 * t, 0), P3(20, 0), obs);
    ASSERT_EQ(b.status, MpcStatus::kOk);
    EXPECT_EQ(b.num_avoidance_rows, 0);
    EXPECT_GE(b.min_signed_distance, 1.6 - 1e-12);
    EXPECT_LT(b.min_signed_distance, 1.8);
    EXPECT_LT((a.u - b.u).norm(), 1e-12);
    EXPECT_LT((free_mpc.planned_positions() - mpc.planned_positions()).cwiseAbs().maxCoeff(), 1e-12);
  }
  // At y = 3.4 the same path is in the risk zone (1.4 < 1.5).
  PlanarMpc near(MpcSettings{}, 0.5, 1, kUmin, kUmax);
  near.Step(P3(0, 0), P3(20, 0), {Obstacle(1.0, 3.4)});
  const MpcOutput& c = near.Step(P3(0, 0), P3(20, 0), {Obstacle(1.0, 3.4)});
  EXPECT_GT(c.num_avoidance_rows, 0);
}

// Independent check of one tick's QP: H and g from the prediction matrix,
// rows from the linearisation points (which must be the shifted previous
// plan), then the KKT conditions at the reported solution.
void CheckTick(PlanarMpc& mpc, const Eigen::Vector2d& p0, const Eigen::Vector2d& goal,
               const std::vector<MpcObstacle>& obs, double r_robot, const Eigen::Matrix2Xd* prev_plan) {
  const MpcSettings& s = mpc.settings();
  const int N = mpc.num_knots(), M = static_cast<int>(obs.size()), R = N * M, n = 2 * N + R;
  const double dt = s.step;
  const MpcOutput& out = mpc.Step(P3(p0.x(), p0.y()), P3(goal.x(), goal.y()), obs);
  ASSERT_EQ(out.status, MpcStatus::kOk);

  // Linearisation points.
  const Eigen::Matrix2Xd& lin = mpc.linearization_points();
  for (int k = 1; k <= N; ++k) {
    const Eigen::Vector2d expect = prev_plan ? prev_plan->col(std::min(k, N - 1)).eval() : p0;
    EXPECT_EQ((lin.col(k - 1) - expect).norm(), 0.0) << "knot " << k;
  }

  // Cost.
  const Eigen::MatrixXd B = PredictionMatrix(N, dt);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  H.topLeftCorner(2 * N, 2 * N) = 2 * (s.w_target * B.transpose() * B + s.w_effort * Eigen::MatrixXd::Identity(2 * N, 2 * N));
  H.bottomRightCorner(R, R).diagonal().setConstant(2 * s.w_avoid);
  Eigen::VectorXd d(2 * N);
  for (int k = 0; k < N; ++k) d.segment<2>(2 * k) = p0 - goal;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  g.head(2 * N) = 2 * s.w_target * B.transpose() * d;
  EXPECT_LT((mpc.qp_hessian() - H).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((mpc.qp_gradient() - g).cwiseAbs().maxCoeff(), 1e-12);

  // Rows.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(R, n);
  Eigen::VectorXd l = Eigen::VectorXd::Constant(R, -kInf);
  int active = 0;
  double min_sd = kInf;
  for (int k = 1; k <= N; ++k) {
    for (int j = 0; j < M; ++j) {
      const int r = (k - 1) * M + j;
      const Eigen::Vector2d o = obs[j].p.head<2>() + k * dt * obs[j].v.head<2>();
      const Eigen::Vector2d pb = lin.col(k - 1);
      const double sd = (pb - o).norm() - r_robot - s.d_obs;
      min_sd = std::min(min_sd, sd);
      const Eigen::Vector2d nrm = (pb - o).normalized();
      // n^T (p0 + B_k u - o) + s >= r + d_obs
      C.row(r).head(2 * N) = nrm.transpose() * B.middleRows(2 * (k - 1), 2);
      C(r, 2 * N + r) = 1;
      if (sd < s.d_risk) {
        l[r] = r_robot + s.d_obs - nrm.dot(p0 - o);
        ++active;
      }
    }
  }
  EXPECT_EQ(out.num_avoidance_rows, active);
  EXPECT_GT(active, 0) << "the check needs an obstacle in the risk zone";
  EXPECT_NEAR(out.min_signed_distance, min_sd, 1e-12);
  EXPECT_LT((mpc.qp_constraints() - C).cwiseAbs().maxCoeff(), 1e-14);
  for (int r = 0; r < R; ++r) {
    if (std::isinf(l[r])) {
      EXPECT_EQ(mpc.qp_constraint_lower()[r], -kInf) << "row " << r;
    } else {
      EXPECT_NEAR(mpc.qp_constraint_lower()[r], l[r], 1e-12) << "row " << r;
    }
    EXPECT_EQ(mpc.qp_constraint_upper()[r], kInf);
  }

  // KKT at the reported solution: H z + g + z_b + C^T z_c = 0, feasibility,
  // signs (lower side active: z <= 0), complementarity.
  const QpResult& res = mpc.qp_result();
  const Eigen::VectorXd& z = res.x;
  const Eigen::VectorXd stat = H * z + g + res.z_bounds + C.transpose() * res.z_constraints;
  EXPECT_LT(stat.cwiseAbs().maxCoeff(), 1e-9);
  const double tol = 1e-8;
  for (int i = 0; i < n; ++i) {
    const double lo = i < 2 * N ? kUmin[i % 2] : 0.0, hi = i < 2 * N ? kUmax[i % 2] : kInf;
    EXPECT_GE(z[i], lo - tol);
    EXPECT_LE(z[i], hi + tol);
    const double zb = res.z_bounds[i];
    if (zb < 0) {
      EXPECT_NEAR(z[i], lo, tol) << "bound multiplier without active lower bound, i = " << i;
    }
    if (zb > 0) {
      EXPECT_NEAR(z[i], hi, tol) << "bound multiplier without active upper bound, i = " << i;
    }
  }
  const Eigen::VectorXd Cz = C * z;
  int active_rows = 0;
  for (int r = 0; r < R; ++r) {
    if (!std::isinf(l[r])) {
      EXPECT_GE(Cz[r], l[r] - tol * (1 + std::abs(l[r])));
    }
    EXPECT_LE(res.z_constraints[r], 0.0);
    if (res.z_constraints[r] < 0) {
      ++active_rows;
      EXPECT_NEAR(Cz[r], l[r], tol * (1 + std::abs(l[r])));
    }
  }
  EXPECT_GT(active_rows, 0) << "the check needs an active half-space";
  // Slacks: s_kj = max(0, l - n^T(...)) at the optimum of a quadratic slack
  // penalty is implied by the KKT conditions; check the output reports them.
  EXPECT_NEAR(out.max_slack, R > 0 ? std::max(0.0, z.tail(R).maxCoeff()) : 0.0, 1e-15);
  // The plan is the integrated input sequence.
  const Eigen::VectorXd p = B * z.head(2 * N);
  for (int k = 0; k < N; ++k) {
    EXPECT_NEAR((mpc.planned_positions().col(k) - (p0 + p.segment<2>(2 * k))).norm(), 0.0, 1e-12);
  }
  EXPECT_NEAR((out.u - z.head<2>()).norm(), 0.0, 1e-12);
}

TEST(Mpc, TickQpIsTheDocumentedOneAndSatisfiesKkt) {
  const double r = 0.5;
  PlanarMpc mpc(MpcSettings{}, r, 1, kUmin, kUmax);
  Eigen::Vector2d p(-5, -0.5);
  const Eigen::Vector2d goal(20, -0.5);
  MpcObstacle o = Obstacle(3.0, 0.0, -4.0, 0.0);
  // First tick: linearised at the robot's position. The obstacle sphere
  // reaches the risk zone of p0 within the horizon (3 - 6 = -3 at k = N).
  CheckTick(mpc, p, goal, {o}, r, nullptr);
  for (int t = 0; t < 40; ++t) {
    p += 0.01 * mpc.Step(P3(p.x(), p.y()), P3(goal.x(), goal.y()), {o}).u;
    o.p += 0.01 * o.v;
    if (t % 13 == 0) {
      const Eigen::Matrix2Xd plan = mpc.planned_positions();
      CheckTick(mpc, p, goal, {o}, r, &plan);
    }
  }
  // Two obstacles, one of them static.
  PlanarMpc two(MpcSettings{}, r, 2, kUmin, kUmax);
  const std::vector<MpcObstacle> obs{Obstacle(2.0, 0.3), Obstacle(6.0, -1.0, -2.0, 0.5)};
  CheckTick(two, Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0), obs, r, nullptr);
  const Eigen::Matrix2Xd plan = two.planned_positions();
  CheckTick(two, Eigen::Vector2d(0.01, 0), Eigen::Vector2d(10, 0), obs, r, &plan);
}

TEST(Mpc, StaticSphereInTheWayIsPassed) {
  const double r = 0.5;
  PlanarMpc mpc(MpcSettings{}, r, 1, kUmin, kUmax);
  const ClosedLoop cl = Simulate(mpc, Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0), Obstacle(5.0, 0.1), 40.0, r);
  std::printf("[static sphere] min sphere clearance %.4f m, max slack %.4f, max |dy| %.3f m, goal at %.2f s\n",
              cl.min_clearance, cl.max_slack, cl.max_abs_dy, cl.time_to_goal);
  EXPECT_EQ(cl.fallbacks, 0);
  EXPECT_GE(cl.min_clearance, -0.05);
  EXPECT_GT(cl.max_abs_dy, 1.5);  // it went around (the sphere's half width plus the robot is 2 m)
  EXPECT_LT(cl.time_to_goal, 20.0);
}

TEST(Mpc, MovingRectangleOfThePaper) {
  const double r = 0.5;
  PlanarMpc mpc(MpcSettings{}, r, 1, kUmin, kUmax);
  const Eigen::Vector2d half(1.5, 0.2);
  const ClosedLoop cl = Simulate(mpc, Eigen::Vector2d(-5, -0.5), Eigen::Vector2d(20, -0.5),
                                 Obstacle(5.0, 0.0, -4.0, 0.0), 40.0, r, &half);
  std::printf(
      "[moving rectangle] min sphere clearance %.4f m, min rectangle clearance %.4f m, max slack %.4f, "
      "max |y + 0.5| %.3f m, goal at %.2f s\n",
      cl.min_clearance, cl.min_box_clearance, cl.max_slack, cl.max_abs_dy, cl.time_to_goal);
  EXPECT_EQ(cl.fallbacks, 0);
  // With the paper's w_avoid = 10 the quadratic slack is cheap: the robot
  // cuts into the obstacle sphere by about the slack the QP reports (0.12 m
  // measured), but stays clear of the rectangle the sphere covers.
  EXPECT_GE(cl.min_clearance, -0.15);
  EXPECT_GE(cl.min_clearance, -cl.max_slack);
  EXPECT_GT(cl.min_box_clearance, 0.5);
  EXPECT_GT(cl.max_abs_dy, 1.0);
  EXPECT_LT(cl.time_to_goal, 40.0);

  // A heavier slack weight removes the overlap (up to the motion between
  // knots): the overlap above is the price of the soft constraint.
  MpcSettings stiff;
  stiff.w_avoid = 1000;
  PlanarMpc mpc2(stiff, r, 1, kUmin, kUmax);
  const ClosedLoop c2 = Simulate(mpc2, Eigen::Vector2d(-5, -0.5), Eigen::Vector2d(20, -0.5),
                                 Obstacle(5.0, 0.0, -4.0, 0.0), 40.0, r, &half);
  std::printf("[moving rectangle, w_avoid = 1000] min sphere clearance %.4f m, max slack %.4f, max |y + 0.5| %.3f m\n",
              c2.min_clearance, c2.max_slack, c2.max_abs_dy);
  EXPECT_EQ(c2.fallbacks, 0);
  EXPECT_GE(c2.min_clearance, -0.02);
  EXPECT_LT(c2.time_to_goal, 40.0);
}

TEST(Mpc, InvalidInputGivesFallback) {
  // U excludes 0 on both axes: the fallback is the corner nearest 0.
  const Eigen::Vector2d umin(0.2, -1.0), umax(1.0, -0.5);
  PlanarMpc mpc(MpcSettings{}, 0.5, 1, umin, umax);
  const Eigen::Vector3d p = P3(0, 0), goal = P3(10, 0);
  const std::vector<MpcObstacle> good{Obstacle(3, 1)};
  ASSERT_EQ(mpc.Step(p, goal, good).status, MpcStatus::kOk);
  const Eigen::Matrix2Xd plan = mpc.planned_positions();
  std::vector<std::vector<MpcObstacle>> obs_cases{good, good, {Obstacle(kNan, 0)}, {Obstacle(0, 0, kInf, 0)}, {},
                                                  {good[0], good[0]}};
  std::vector<Eigen::Vector3d> p_cases{P3(kNan, 0), p, p, p, p, p};
  std::vector<Eigen::Vector3d> goal_cases{goal, Eigen::Vector3d(0, 0, kInf), goal, goal, goal, goal};
  for (size_t c = 0; c < obs_cases.size(); ++c) {
    const MpcOutput& o = mpc.Step(p_cases[c], goal_cases[c], obs_cases[c]);
    EXPECT_EQ(o.status, MpcStatus::kInvalidInput) << "case " << c;
    EXPECT_EQ(o.qp_status, QpStatus::kInvalidInput);
    EXPECT_TRUE(o.u.allFinite());
    EXPECT_EQ(o.u, Eigen::Vector2d(0.2, -0.5));
    EXPECT_EQ(o.max_slack, 0.0);
    EXPECT_EQ(mpc.planned_positions(), plan) << "an invalid tick keeps the plan";
  }
  EXPECT_EQ(mpc.Step(p, goal, good).status, MpcStatus::kOk);
}

TEST(Mpc, QpFailureGivesFallback) {
  MpcSettings s;
  s.qp.max_iterations = 1;  // the first solve needs dozens of working-set changes
  PlanarMpc mpc(s, 0.5, 1, kUmin, kUmax);
  const MpcOutput& o = mpc.Step(P3(0, 0), P3(10, 0), {Obstacle(3, 0.2)});
  EXPECT_EQ(o.status, MpcStatus::kFallback);
  EXPECT_EQ(o.qp_status, QpStatus::kMaxIterations);
  EXPECT_EQ(o.u, Eigen::Vector2d::Zero());
  for (int k = 0; k < mpc.num_knots(); ++k) EXPECT_EQ(mpc.planned_positions().col(k), Eigen::Vector2d::Zero());
  // The next tick linearises around the held (fallback) plan.
  mpc.Step(P3(0, 0), P3(10, 0), {Obstacle(3, 0.2)});
  EXPECT_EQ(mpc.linearization_points().col(5), Eigen::Vector2d::Zero());
}

TEST(Mpc, ResetForgetsThePlan) {
  PlanarMpc mpc(MpcSettings{}, 0.5, 0, kUmin, kUmax);
  mpc.Step(P3(0, 0), P3(10, 0), {});
  mpc.Step(P3(0, 0), P3(10, 0), {});
  EXPECT_NEAR(mpc.linearization_points().col(0).x(), 2 * 0.05, 1e-12);  // shifted plan
  mpc.Reset();
  mpc.Step(P3(3, 4), P3(10, 0), {});
  for (int k = 0; k < mpc.num_knots(); ++k) EXPECT_EQ(mpc.linearization_points().col(k), Eigen::Vector2d(3, 4));
}

void ExpectThrowsWith(const std::string& needle, auto&& f) { testing::ExpectInvalidArgument(f, {needle}); }

TEST(Mpc, ValidateNamesTheField) {
  EXPECT_NO_THROW(Validate(MpcSettings{}));
  struct Field {
    const char* name;
    double MpcSettings::*member;
  };
  const Field fields[] = {{"horizon", &MpcSettings::horizon}, {"step", &MpcSettings::step},
                          {"d_risk", &MpcSettings::d_risk},   {"d_obs", &MpcSettings::d_obs},
                          {"w_target", &MpcSettings::w_target}, {"w_effort", &MpcSettings::w_effort},
                          {"w_avoid", &MpcSettings::w_avoid}};
  for (const Field& f : fields) {
    for (double bad : {-1.0, 0.0, kNan, kInf, -kInf}) {
      MpcSettings s;
      s.*f.member = bad;
      const std::string name = std::string("mpc.") + f.name + " must be finite and > 0";
      ExpectThrowsWith(name, [&] { Validate(s); });
      ExpectThrowsWith(name, [&] { PlanarMpc(s, 0.5, 1, kUmin, kUmax); });
    }
  }
  MpcSettings s;
  s.d_obs = -1;
  ExpectThrowsWith("mpc.d_obs must be finite and > 0, got -1", [&] { Validate(s); });
  ExpectThrowsWith("cfg.d_obs must be finite and > 0, got -1", [&] { Validate(s, "cfg"); });
  s = MpcSettings{};
  s.step = 2.0;
  ExpectThrowsWith("mpc.step must be <= horizon, got 2", [&] { Validate(s); });
  s = MpcSettings{};
  s.step = 1e-9;
  ExpectThrowsWith("mpc.horizon", [&] { Validate(s); });
  s = MpcSettings{};
  s.qp.tolerance = 0;
  ExpectThrowsWith("QpSettings.tolerance", [&] { PlanarMpc(s, 0.5, 1, kUmin, kUmax); });
  ExpectThrowsWith("PlanarMpc.robot_radius must be finite and > 0, got 0",
                   [&] { PlanarMpc(MpcSettings{}, 0.0, 1, kUmin, kUmax); });
  ExpectThrowsWith("PlanarMpc.robot_radius", [&] { PlanarMpc(MpcSettings{}, kNan, 1, kUmin, kUmax); });
  ExpectThrowsWith("PlanarMpc.num_obstacles must be >= 0, got -1",
                   [&] { PlanarMpc(MpcSettings{}, 0.5, -1, kUmin, kUmax); });
  ExpectThrowsWith("PlanarMpc.u_min[1]", [&] { PlanarMpc(MpcSettings{}, 0.5, 1, kUmin, Eigen::Vector2d(1, -2)); });
  ExpectThrowsWith("PlanarMpc.u_min[0]",
                   [&] { PlanarMpc(MpcSettings{}, 0.5, 1, Eigen::Vector2d(kNan, -1), kUmax); });
  ExpectThrowsWith("PlanarMpc.u_min[0]",
                   [&] { PlanarMpc(MpcSettings{}, 0.5, 1, Eigen::Vector2d(-kInf, -1), kUmax); });
  EXPECT_NO_THROW(PlanarMpc(MpcSettings{}, 0.5, 0, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.5, 0.5)));
}

TEST(Mpc, StepIsAllocationFree) {
  PlanarMpc mpc(MpcSettings{}, 0.5, 1, kUmin, kUmax);
  MpcSettings failing;
  failing.qp.max_iterations = 1;
  PlanarMpc fail(failing, 0.5, 1, kUmin, kUmax);
  PlanarMpc two(MpcSettings{}, 0.5, 2, kUmin, kUmax);
  std::vector<MpcObstacle> obs{Obstacle(5, 0, -4, 0)};
  std::vector<MpcObstacle> obs2{Obstacle(5, 0, -4, 0), Obstacle(2, -1)};
  const std::vector<MpcObstacle> bad{Obstacle(kNan, 0)}, none;
  Eigen::Vector2d p(-5, -0.5), q(-5, -0.5);
  const Eigen::Vector3d goal = P3(20, -0.5);
  double sum = 0;
  int statuses[3] = {0, 0, 0};
  g_allocations = 0;
  g_counting = true;
  for (int t = 0; t < 600; ++t) {
    const MpcOutput& o = mpc.Step(P3(p.x(), p.y()), goal, obs);
    p += 0.01 * o.u;
    const MpcOutput& o2 = two.Step(P3(q.x(), q.y()), goal, obs2);
    q += 0.01 * o2.u;
    obs[0].p += 0.01 * obs[0].v;
    obs2[0].p = obs[0].p;
    ++statuses[static_cast<int>(o.status)];
    sum += o.u.sum() + o.max_slack + o2.u.sum();
    if (t % 100 == 0) {
      ++statuses[static_cast<int>(mpc.Step(P3(p.x(), p.y()), goal, bad).status)];
      ++statuses[static_cast<int>(mpc.Step(P3(p.x(), p.y()), goal, none).status)];
      ++statuses[static_cast<int>(fail.Step(P3(p.x(), p.y()), goal, obs).status)];
    }
    if (t == 300) mpc.Reset();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_GT(statuses[static_cast<int>(MpcStatus::kOk)], 0);
  EXPECT_GT(statuses[static_cast<int>(MpcStatus::kFallback)], 0);
  EXPECT_GT(statuses[static_cast<int>(MpcStatus::kInvalidInput)], 0);
}

}  // namespace
}  // namespace tvcbf::baselines
