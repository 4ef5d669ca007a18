// CbfQp's relaxation modes (hard_bounds, soft_bounds, soft_bounds_clip)
// against an independent reference: the least-squares relaxation minimises
//
//   f(u) = (u - u_ref)^T W (u - u_ref)
//          + rho (sum_i max(0, (l_i - C_i u) / |C_i|)^2 + sum_j dist(u_j, [u_min_j, u_max_j])^2),
//
// the QP's slacks minimised out in closed form. f is convex and C^1 with a
// piecewise-constant Hessian; the reference minimises it by a damped
// generalised Newton method (no QP, no active set of the solver).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tvcbf/filter/cbf_qp.h"
#include "test_rng.h"

namespace tvcbf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  Eigen::VectorXd u_ref, u_min, u_max, w;
  Eigen::MatrixXd C;
  Eigen::VectorXd l;
  double rho = 1e6;
};

double F(const Problem& p, const Eigen::VectorXd& u, Eigen::VectorXd* grad, Eigen::MatrixXd* hess) {
  const int n = static_cast<int>(u.size());
  const Eigen::VectorXd d = u - p.u_ref;
  double f = d.dot(p.w.cwiseProduct(d));
  if (grad) *grad = 2 * p.w.cwiseProduct(d);
  if (hess) *hess = (2 * p.w).asDiagonal();
  for (int i = 0; i < p.C.rows(); ++i) {
    const double nrm = p.C.row(i).norm();
    const double s = nrm > 0 ? 1 / nrm : 1;
    const double v = s * (p.l[i] - p.C.row(i).dot(u));
    if (v <= 0) continue;
    f += p.rho * v * v;
    if (grad) *grad -= 2 * p.rho * v * s * p.C.row(i).transpose();
    if (hess) *hess += 2 * p.rho * s * s * p.C.row(i).transpose() * p.C.row(i);
  }
  for (int j = 0; j < n; ++j) {
    const double e = u[j] < p.u_min[j] ? u[j] - p.u_min[j] : (u[j] > p.u_max[j] ? u[j] - p.u_max[j] : 0.0);
    if (e == 0) continue;
    f += p.rho * e * e;
    if (grad) (*grad)[j] += 2 * p.rho * e;
    if (hess) (*hess)(j, j) += 2 * p.rho;
  }
  return f;
}

// Damped generalised Newton with backtracking on f.
Eigen::VectorXd ReferenceMinimiser(const Problem& p) {
  Eigen::VectorXd u = p.u_ref;
  Eigen::VectorXd g;
  Eigen::MatrixXd H;
  for (int it = 0; it < 200; ++it) {
    const double f = F(p, u, &g, &H);
    const Eigen::VectorXd step = -H.ldlt().solve(g);
    double t = 1;
    while (t > 1e-12 && F(p, u + t * step, nullptr, nullptr) > f + 1e-4 * t * g.dot(step)) t *= 0.5;
    u += t * step;
    if (t * step.norm() < 1e-13 * (1 + u.norm())) break;
  }
  return u;
}

Problem RandomInfeasible(testing::Rng& rng, int n, int m) {
  // Rows that no u in U satisfies: an (almost) unreachable half-space plus random ones.
  Problem p;
  p.u_ref = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.U(-2, 2); });
  p.u_min = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.U(-2, -0.5); });
  p.u_max = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.U(0.5, 2); });
  p.w = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.U(0.5, 3); });
  p.C.resize(m, n);
  p.l.resize(m);
  for (int i = 0; i < m; ++i) {
    p.C.row(i) = Eigen::VectorXd::NullaryExpr(n, [&] { return rng.N(); }).transpose() * rng.U(0.1, 10);
    // Bound above the row's largest value over U for the first row (infeasible), random for the rest.
    const double top = p.C.row(i).cwiseAbs().dot(p.u_max.cwiseAbs().cwiseMax(p.u_min.cwiseAbs()));
    p.l[i] = i == 0 ? top * rng.U(1.1, 3) : rng.U(-1, 1) * top;
  }
  return p;
}

CbfQpSettings Settings(const Problem& p, RelaxationMode mode) {
  CbfQpSettings s;
  s.u_min = p.u_min;
  s.u_max = p.u_max;
  s.weights = p.w;
  s.relaxation_weight = p.rho;
  s.relaxation = mode;
  return s;
}

TEST(CbfQpRelaxation, NamesRoundTrip) {
  for (RelaxationMode m : {RelaxationMode::kHardBounds, RelaxationMode::kSoftBounds, RelaxationMode::kSoftBoundsClip}) {
    EXPECT_EQ(EnumFromName<RelaxationMode>(EnumName(m)), m);
  }
  EXPECT_EQ(EnumName(RelaxationMode::kSoftBoundsClip), "soft_bounds_clip");
}

TEST(CbfQpRelaxation, InvalidModeIsRejectedByName) {
  Problem p;
  p.u_min = Eigen::VectorXd::Constant(2, -1);
  p.u_max = Eigen::VectorXd::Constant(2, 1);
  p.w = Eigen::VectorXd::Ones(2);
  CbfQpSettings s = Settings(p, static_cast<RelaxationMode>(7));
  try {
    CbfQp qp(2, 1, s, "controller");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.relaxation"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("7"), std::string::npos) << e.what();
  }
}

// The least-squares modes against the reference minimiser (random problems,
// n = 1..4 inputs, 1..6 rows, some rows zero or with l = -inf).
TEST(CbfQpRelaxation, SoftBoundsMatchesReferenceMinimiser) {
  testing::Rng rng(15);
  int relaxed = 0, left = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = rng.I(1, 4), m = rng.I(1, 6);
    Problem p = RandomInfeasible(rng, n, m);
    p.rho = trial % 2 ? 1e6 : rng.U(1, 100);
    if (m > 2 && trial % 5 == 0) p.C.row(m - 1).setZero();  // a zero row (culled-style) ...
    if (m > 2 && trial % 5 == 0) p.l[m - 1] = -kInf;        // ... with no bound
    if (trial % 7 == 0) {                                   // an unbounded input
      p.u_min[0] = -kInf;
      p.u_max[0] = kInf;
    }
    const Eigen::VectorXd ref = ReferenceMinimiser(p);
    CbfQp soft(n, m, Settings(p, RelaxationMode::kSoftBounds));
    CbfQp clip(n, m, Settings(p, RelaxationMode::kSoftBoundsClip));
    const FilterStatus ss = soft.Solve(p.u_ref, p.C, p.l);
    const FilterStatus sc = clip.Solve(p.u_ref, p.C, p.l);
    // Infeasible with U hard (first row) unless the unbounded input reaches it.
    if (ss == FilterStatus::kOk) {
      EXPECT_EQ(sc, FilterStatus::kOk);
      continue;
    }
    ++relaxed;
    ASSERT_EQ(ss, FilterStatus::kRelaxed) << "trial " << trial;
    ASSERT_EQ(sc, FilterStatus::kRelaxed) << "trial " << trial;
    const double scale = 1 + ref.norm();
    EXPECT_LT((soft.u() - ref).norm(), 1e-6 * scale) << "trial " << trial << " n " << n << " m " << m;
    // The objective value agrees to the QP's accuracy (a stronger, scale-free check).
    const double f_ref = F(p, ref, nullptr, nullptr), f_qp = F(p, soft.u(), nullptr, nullptr);
    EXPECT_LE(f_qp, f_ref * (1 + 1e-7) + 1e-9) << "trial " << trial;
    const Eigen::VectorXd clipped = ref.cwiseMax(p.u_min).cwiseMin(p.u_max);
    EXPECT_LT((clip.u() - clipped).norm(), 1e-6 * scale) << "trial " << trial;
    EXPECT_TRUE((clip.u().array() >= p.u_min.array()).all() && (clip.u().array() <= p.u_max.array()).all());
    // max_slack: the largest row violation at the final command.
    double viol = 0, viol_clip = 0;
    for (int i = 0; i < m; ++i) {
      if (!(p.l[i] > -kInf)) continue;
      viol = std::max(viol, p.l[i] - p.C.row(i).dot(soft.u()));
      viol_clip = std::max(viol_clip, p.l[i] - p.C.row(i).dot(clip.u()));
    }
    EXPECT_NEAR(soft.max_slack(), viol, 1e-12 * (1 + viol));
    EXPECT_NEAR(clip.max_slack(), viol_clip, 1e-12 * (1 + viol_clip));
    const bool outside = ((soft.u().array() < p.u_min.array() - 1e-7) || (soft.u().array() > p.u_max.array() + 1e-7)).any();
    const bool inside = ((soft.u().array() >= p.u_min.array()) && (soft.u().array() <= p.u_max.array())).all();
    if (outside || inside) {  // (the rounding band between the two is skipped)
      EXPECT_EQ(soft.left_bounds(), outside) << "trial " << trial;
    }
    left += outside;
    EXPECT_FALSE(clip.left_bounds());
    // The unclipped solution: soft's command for soft_bounds, clipped to clip's command.
    EXPECT_EQ(soft.u_unclipped(), soft.u());
    EXPECT_LT((clip.u_unclipped() - soft.u()).norm(), 1e-6 * scale) << "trial " << trial;
    // Active flags: a row is active at the least-squares point iff it is violated or binding there
    // (positive multiplier); a clearly satisfied row is never active.
    for (int i = 0; i < m; ++i) {
      const double nrm = p.C.row(i).norm();
      if (!(p.l[i] > -kInf) || nrm == 0) continue;
      const double gap = (p.C.row(i).dot(ref) - p.l[i]) / nrm;
      if (gap > 1e-5) {
        EXPECT_EQ(soft.active()[i], 0) << "trial " << trial << " row " << i;
      }
      if (gap < -1e-5) {
        EXPECT_EQ(soft.active()[i], 1) << "trial " << trial << " row " << i;
      }
    }
  }
  EXPECT_GT(relaxed, 200);  // the test exercised the relaxation ...
  EXPECT_GT(left, 100);     // ... and commands outside U
}

// A feasible QP gives the same command in every mode; hard_bounds keeps U.
TEST(CbfQpRelaxation, ModesAgreeWhenFeasibleAndHardKeepsU) {
  testing::Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = rng.I(1, 4), m = rng.I(1, 5);
    Problem p = RandomInfeasible(rng, n, m);
    CbfQp hard(n, m, Settings(p, RelaxationMode::kHardBounds));
    CbfQp soft(n, m, Settings(p, RelaxationMode::kSoftBounds));
    // Infeasible: hard stays in U with its slack, soft leaves U or not.
    ASSERT_EQ(hard.Solve(p.u_ref, p.C, p.l), FilterStatus::kRelaxed);
    EXPECT_TRUE((hard.u().array() >= p.u_min.array()).all() && (hard.u().array() <= p.u_max.array()).all());
    EXPECT_FALSE(hard.left_bounds());
    // Feasible: drop the unreachable first row.
    p.l[0] = -1e3;
    CbfQp clip(n, m, Settings(p, RelaxationMode::kSoftBoundsClip));
    const FilterStatus a = hard.Solve(p.u_ref, p.C, p.l), b = soft.Solve(p.u_ref, p.C, p.l), c = clip.Solve(p.u_ref, p.C, p.l);
    if (a != FilterStatus::kOk) continue;  // the random rows themselves may be infeasible
    EXPECT_EQ(b, FilterStatus::kOk);
    EXPECT_EQ(c, FilterStatus::kOk);
    EXPECT_EQ(hard.u(), soft.u());
    EXPECT_EQ(hard.u(), clip.u());
    EXPECT_EQ(soft.max_slack(), 0.0);
  }
}

// The closed form of one input, one row: u_ref = 0, U = [-1, 1], row u >= 3.
// soft: minimise u^2 + rho ((3 - u)^2 + (u - 1)^2) -> u = 4 rho / (1 + 2 rho);
// clip: 1; hard: 1 with slack 2.
TEST(CbfQpRelaxation, OneInputClosedForm) {
  for (double rho : {1.0, 10.0, 1e6}) {
    Problem p;
    p.u_ref = Eigen::VectorXd::Zero(1);
    p.u_min = Eigen::VectorXd::Constant(1, -1);
    p.u_max = Eigen::VectorXd::Constant(1, 1);
    p.w = Eigen::VectorXd::Ones(1);
    p.C = Eigen::MatrixXd::Constant(1, 1, 2.0);  // 2 u >= 6: scaled to u >= 3
    p.l = Eigen::VectorXd::Constant(1, 6.0);
    p.rho = rho;
    CbfQp soft(1, 1, Settings(p, RelaxationMode::kSoftBounds));
    CbfQp clip(1, 1, Settings(p, RelaxationMode::kSoftBoundsClip));
    CbfQp hard(1, 1, Settings(p, RelaxationMode::kHardBounds));
    ASSERT_EQ(soft.Solve(p.u_ref, p.C, p.l), FilterStatus::kRelaxed);
    ASSERT_EQ(clip.Solve(p.u_ref, p.C, p.l), FilterStatus::kRelaxed);
    ASSERT_EQ(hard.Solve(p.u_ref, p.C, p.l), FilterStatus::kRelaxed);
    const double u = 4 * rho / (1 + 2 * rho);
    EXPECT_NEAR(soft.u()[0], u, 1e-9);
    EXPECT_NEAR(soft.max_slack(), 6 - 2 * u, 1e-9);
    EXPECT_TRUE(soft.left_bounds());
    EXPECT_NEAR(clip.u()[0], 1.0, 1e-12);
    EXPECT_NEAR(clip.max_slack(), 4.0, 1e-9);
    EXPECT_NEAR(hard.u()[0], 1.0, 1e-12);
    EXPECT_NEAR(hard.max_slack(), 4.0, 1e-6);
  }
}

// Packed rows (num_rows < m) and per-tick bounds, as the culling filter uses them.
TEST(CbfQpRelaxation, PackedRowsAndPerTickBounds) {
  testing::Rng rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = rng.I(1, 3), m = 6, k = rng.I(1, 5);
    Problem p = RandomInfeasible(rng, n, m);
    CbfQp soft(n, m, Settings(p, RelaxationMode::kSoftBounds));
    Problem pk = p;
    pk.C = p.C.topRows(k);
    pk.l = p.l.head(k);
    pk.u_min = p.u_min * 0.5;
    pk.u_max = p.u_max * 0.5;
    ASSERT_EQ(soft.Solve(p.u_ref, p.C, p.l, pk.u_min, pk.u_max, k), FilterStatus::kRelaxed);
    const Eigen::VectorXd ref = ReferenceMinimiser(pk);
    EXPECT_LT((soft.u() - ref).norm(), 1e-6 * (1 + ref.norm())) << "trial " << trial;
    for (int r = k; r < m; ++r) EXPECT_EQ(soft.active()[r], 0);
  }
}

TEST(CbfQpRelaxation, NonFiniteInputFallsBackInEveryMode) {
  for (RelaxationMode mode : {RelaxationMode::kSoftBounds, RelaxationMode::kSoftBoundsClip}) {
    Problem p;
    p.u_ref = Eigen::VectorXd::Zero(2);
    p.u_min = Eigen::VectorXd::Constant(2, -1);
    p.u_max = Eigen::VectorXd::Constant(2, 1);
    p.w = Eigen::VectorXd::Ones(2);
    CbfQp qp(2, 1, Settings(p, mode));
    Eigen::MatrixXd C(1, 2);
    C << std::nan(""), 1;
    EXPECT_EQ(qp.Solve(p.u_ref, C, Eigen::VectorXd::Constant(1, 5)), FilterStatus::kInvalidInput);
    EXPECT_TRUE(qp.u().allFinite());
    C << 1e300, 1e300;  // finite but extreme: the relaxed solve must not return a non-finite command
    const FilterStatus st = qp.Solve(p.u_ref, C, Eigen::VectorXd::Constant(1, 1e308));
    EXPECT_TRUE(qp.u().allFinite()) << FilterStatusName(st);
    EXPECT_TRUE(st == FilterStatus::kFallback || st == FilterStatus::kRelaxed) << FilterStatusName(st);
  }
}

// A row with huge finite entries (|C_i|^2 overflows) is scaled like any other:
// U = [-1, 1]^2, rows u_1 >= 3 and -a u_1 >= -1.5 a (u_1 <= 1.5): the soft
// answer minimises (3 - u)^2 + (u - 1.5)^2 + (u - 1)^2 -> 11/6, whatever a.
TEST(CbfQpRelaxation, HugeRowsAreScaledNotDropped) {
  for (double a : {1.0, 1e100, 1e155, 1e200, 1e300}) {
    Problem p;
    p.u_ref = Eigen::VectorXd::Zero(2);
    p.u_min = Eigen::VectorXd::Constant(2, -1);
    p.u_max = Eigen::VectorXd::Constant(2, 1);
    p.w = Eigen::VectorXd::Ones(2);
    p.C = Eigen::MatrixXd::Zero(2, 2);
    p.C(0, 0) = 1;
    p.C(1, 0) = -a;
    p.l = Eigen::Vector2d(3, -1.5 * a);
    CbfQp soft(2, 2, Settings(p, RelaxationMode::kSoftBounds));
    ASSERT_EQ(soft.Solve(p.u_ref, p.C, p.l), FilterStatus::kRelaxed) << a;
    EXPECT_NEAR(soft.u()[0], 11.0 / 6.0, 1e-5) << a;
    EXPECT_NEAR(soft.u()[1], 0.0, 1e-9) << a;
    EXPECT_EQ(soft.active()[1], 1) << a;  // violated at 11/6 > 1.5: active
  }
}

// A zero row with a positive bound (0 >= l > 0) can only be met by its slack:
// it is violated by exactly l whatever u is, and does not move u.
TEST(CbfQpRelaxation, ZeroRowWithPositiveBound) {
  Problem p;
  p.u_ref = Eigen::Vector2d(0.5, -0.25);
  p.u_min = Eigen::VectorXd::Constant(2, -1);
  p.u_max = Eigen::VectorXd::Constant(2, 1);
  p.w = Eigen::VectorXd::Ones(2);
  p.C = Eigen::MatrixXd::Zero(1, 2);
  p.l = Eigen::VectorXd::Constant(1, 0.7);
  for (RelaxationMode mode : {RelaxationMode::kSoftBounds, RelaxationMode::kSoftBoundsClip}) {
    CbfQp qp(2, 1, Settings(p, mode));
    ASSERT_EQ(qp.Solve(p.u_ref, p.C, p.l), FilterStatus::kRelaxed);
    EXPECT_NEAR((qp.u() - p.u_ref).norm(), 0.0, 1e-9);
    EXPECT_NEAR(qp.max_slack(), 0.7, 1e-12);
  }
}

}  // namespace
}  // namespace tvcbf
