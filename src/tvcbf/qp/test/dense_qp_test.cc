// Checks of DenseQp: closed forms, KKT conditions on thousands of random
// problems (feasible, degenerate, with equalities), an independent oracle
// (exhaustive active-set enumeration) on small problems, provably infeasible
// problems with their Farkas certificates, warm starts and input validation.
#include "tvcbf/qp/dense_qp.h"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "expect_invalid.h"
#include "tvcbf/qp/test/random_qp.h"

namespace tvcbf {
namespace {

using testing::FeasibleOptions;
using testing::kInf;
using testing::QpProblem;
using testing::QpRng;
using testing::RandomFeasibleQp;
using testing::RandomGeneralQp;
using testing::RandomInfeasibleQp;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Problem counts of the random tests, multiplied by $TVCBF_QP_TEST_SCALE
// (default 1) for longer stress runs.
int Scaled(int count) {
  const char* env = std::getenv("TVCBF_QP_TEST_SCALE");
  const int scale = env ? std::max(1, std::atoi(env)) : 1;
  return count * scale;
}

double InfNorm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// KKT conditions of a reported solution, to tolerance tol (relative):
// stationarity, primal feasibility, dual signs and complementarity.
::testing::AssertionResult CheckKkt(const QpProblem& P, const QpResult& r, double tol = 1e-7) {
  const int n = P.n(), m = P.m();
  std::ostringstream err;
  if (r.status != QpStatus::kSolved) return ::testing::AssertionFailure() << "status " << QpStatusName(r.status);
  if (!r.x.allFinite() || !r.z_bounds.allFinite() || !r.z_constraints.allFinite()) {
    return ::testing::AssertionFailure() << "non-finite output";
  }
  const Eigen::VectorXd Hx = P.H * r.x;
  const Eigen::VectorXd Ctz = m ? Eigen::VectorXd(P.C.transpose() * r.z_constraints) : Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd res = Hx + P.g + r.z_bounds + Ctz;
  const double scale = 1 + std::max({InfNorm(Hx), InfNorm(P.g), InfNorm(r.z_bounds), InfNorm(Ctz)});
  if (InfNorm(res) > tol * scale) err << "stationarity residual " << InfNorm(res) << " (scale " << scale << "); ";
  // One side (value a of c^T x, row norm nc, bounds lo/hi, multiplier z).
  auto check = [&](const char* what, int i, double a, double nc, double lo, double hi, double z) {
    const double tlo = tol * (nc + std::abs(lo)), thi = tol * (nc + std::abs(hi));
    if (a < lo - tlo) err << what << " " << i << " below lower by " << lo - a << "; ";
    if (a > hi + thi) err << what << " " << i << " above upper by " << a - hi << "; ";
    if (z > 0 && !(std::abs(a - hi) <= thi)) err << what << " " << i << " z=" << z << " > 0 but upper inactive; ";
    if (z < 0 && !(std::abs(a - lo) <= tlo)) err << what << " " << i << " z=" << z << " < 0 but lower inactive; ";
  };
  for (int j = 0; j < n; ++j) check("bound", j, r.x[j], 1.0, P.lb[j], P.ub[j], r.z_bounds[j]);
  for (int i = 0; i < m; ++i) {
    check("row", i, P.C.row(i).dot(r.x), P.C.row(i).norm(), P.l[i], P.u[i], r.z_constraints[i]);
  }
  const double f = 0.5 * r.x.dot(Hx) + P.g.dot(r.x);
  if (!(std::abs(f - r.objective) <= 1e-9 * (1 + std::abs(f)))) err << "objective " << r.objective << " vs " << f << "; ";
  if (!err.str().empty()) return ::testing::AssertionFailure() << err.str();
  return ::testing::AssertionSuccess();
}

// A Farkas certificate of primal infeasibility: C^T z_c + z_b = 0 and
// sum_{z > 0} z hi + sum_{z < 0} z lo < 0 (every referenced side finite),
// i.e. no x satisfies the constraints. Also x finite and inside the box.
::testing::AssertionResult CheckInfeasible(const QpProblem& P, const QpResult& r, double min_margin = 0) {
  const int n = P.n(), m = P.m();
  if (r.status != QpStatus::kPrimalInfeasible) return ::testing::AssertionFailure() << "status " << QpStatusName(r.status);
  if (!r.x.allFinite()) return ::testing::AssertionFailure() << "non-finite x";
  for (int j = 0; j < n; ++j) {
    if (r.x[j] < P.lb[j] || r.x[j] > P.ub[j]) return ::testing::AssertionFailure() << "x outside the box";
  }
  const double zmax = std::max(InfNorm(r.z_bounds), InfNorm(r.z_constraints));
  if (!(zmax > 0.5 && zmax <= 1 + 1e-12)) return ::testing::AssertionFailure() << "certificate scale " << zmax;
  Eigen::VectorXd res = r.z_bounds;
  if (m) res += P.C.transpose() * r.z_constraints;
  double cmax = 1;
  for (int i = 0; i < m; ++i) cmax = std::max(cmax, P.C.row(i).cwiseAbs().maxCoeff());
  if (InfNorm(res) > 1e-8 * cmax * (1 + n)) return ::testing::AssertionFailure() << "C^T z residual " << InfNorm(res);
  double support = 0;
  auto add = [&](double z, double lo, double hi) {
    if (z > 0) support += z * hi;
    if (z < 0) support += z * lo;
  };
  for (int j = 0; j < n; ++j) add(r.z_bounds[j], P.lb[j], P.ub[j]);
  for (int i = 0; i < m; ++i) add(r.z_constraints[i], P.l[i], P.u[i]);
  if (!(support < -min_margin)) return ::testing::AssertionFailure() << "support value " << support << " not < " << -min_margin;
  return ::testing::AssertionSuccess();
}

// ---------------------------------------------------------------- oracle
// Exhaustive active-set enumeration: for every set of at most n constraints
// (each at one of its finite sides) solve the equality-constrained QP by its
// range-space method, keep the feasible candidate of least objective. The optimum is
// one of the candidates (it has a linearly independent active set), so this
// is the exact optimum, or "infeasible" when no candidate is feasible.
struct OracleResult {
  bool feasible = false;
  Eigen::VectorXd x;
  double objective = kInf;
  long candidates = 0;
};

OracleResult EnumerateActiveSets(const QpProblem& P, double feas_tol = 1e-9) {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
  using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;
  const int n = P.n(), m = P.m();
  struct Side {
    int id;
    Eigen::VectorXd a;
    double b;
  };
  std::vector<Side> sides;
  std::vector<double> norm(n + m, 1.0);
  for (int j = 0; j < n; ++j) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, j);
    if (std::isfinite(P.lb[j])) sides.push_back({j, e, P.lb[j]});
    if (std::isfinite(P.ub[j]) && P.ub[j] != P.lb[j]) sides.push_back({j, e, P.ub[j]});
  }
  for (int i = 0; i < m; ++i) {
    const Eigen::VectorXd c = P.C.row(i).transpose();
    norm[n + i] = c.norm();
    if (norm[n + i] == 0) continue;  // checked for feasibility only
    if (std::isfinite(P.l[i])) sides.push_back({n + i, c / norm[n + i], P.l[i] / norm[n + i]});
    if (std::isfinite(P.u[i]) && P.u[i] != P.l[i]) sides.push_back({n + i, c / norm[n + i], P.u[i] / norm[n + i]});
  }
  // Feasible to feas_tol, relative to |b| and |c| (1 + |x|) (the candidates
  // carry rounding errors of the size of their solve's condition number).
  auto feasible = [&](const Eigen::VectorXd& x) {
    const double xs = 1 + x.cwiseAbs().maxCoeff();
    for (int j = 0; j < n; ++j) {
      if (x[j] < P.lb[j] - feas_tol * (xs + std::abs(P.lb[j])) || x[j] > P.ub[j] + feas_tol * (xs + std::abs(P.ub[j]))) {
        return false;
      }
    }
    for (int i = 0; i < m; ++i) {
      const double a = P.C.row(i).dot(x), nc = norm[n + i];
      if (a < P.l[i] - feas_tol * (nc * xs + std::abs(P.l[i])) || a > P.u[i] + feas_tol * (nc * xs + std::abs(P.u[i]))) {
        return false;
      }
    }
    return true;
  };
  const Eigen::MatrixXd Hinv = P.H.llt().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::VectorXd x0 = -Hinv * P.g;
  OracleResult best;
  std::vector<int> chosen;
  std::vector<char> used(n + m, 0);
  std::function<void(int)> recurse = [&](int start) {
    const int k = static_cast<int>(chosen.size());
    ++best.candidates;
    // Equality-constrained QP by the range-space method (unit rows):
    // x = x0 + H^-1 A^T lambda, (A H^-1 A^T) lambda = b - A x0.
    Small A(k, n);
    SmallVec b(k);
    for (int t = 0; t < k; ++t) {
      A.row(t) = sides[chosen[t]].a.transpose();
      b[t] = sides[chosen[t]].b;
    }
    if (k > 0 && Eigen::FullPivLU<Small>(A).rank() < k) return;  // dependent: supersets are too
    Eigen::VectorXd x = x0;
    if (k > 0) {
      const Small HiAt = Hinv * A.transpose();
      const Small S = A * HiAt;
      const SmallVec lambda = S.ldlt().solve(SmallVec(b - A * x0));
      x += HiAt * lambda;
    }
    const double f = 0.5 * x.dot(P.H * x) + P.g.dot(x);
    if (f < best.objective && feasible(x)) {
      best.feasible = true;
      best.objective = f;
      best.x = x;
    }
    if (k == n) return;
    for (int s = start; s < static_cast<int>(sides.size()); ++s) {
      if (used[sides[s].id]) continue;
      used[sides[s].id] = 1;
      chosen.push_back(s);
      recurse(s + 1);
      chosen.pop_back();
      used[sides[s].id] = 0;
    }
  };
  recurse(0);
  return best;
}

QpResult SolveOnce(const QpProblem& P, const QpSettings& settings = {}) {
  DenseQp qp(P.n(), P.m(), settings);
  P.SolveWith(qp);
  return qp.result();
}

std::string Describe(const QpProblem& P) {
  std::ostringstream os;
  os.precision(17);
  os << "n=" << P.n() << " m=" << P.m() << "\nH=\n" << P.H << "\ng=" << P.g.transpose() << "\nlb=" << P.lb.transpose()
     << "\nub=" << P.ub.transpose() << "\nC=\n" << P.C << "\nl=" << P.l.transpose() << "\nu=" << P.u.transpose();
  return os.str();
}

// ---------------------------------------------------------------- basics

TEST(DenseQp, StatusNames) {
  EXPECT_EQ(QpStatusName(QpStatus::kSolved), "solved");
  EXPECT_EQ(QpStatusName(QpStatus::kPrimalInfeasible), "primal_infeasible");
  EXPECT_EQ(QpStatusName(QpStatus::kMaxIterations), "max_iterations");
  EXPECT_EQ(QpStatusName(QpStatus::kNumericalError), "numerical_error");
  EXPECT_EQ(QpStatusName(QpStatus::kNonConvex), "non_convex");
  EXPECT_EQ(QpStatusName(QpStatus::kInvalidInput), "invalid_input");
}

void ExpectThrowWith(const std::function<void()>& f, const std::string& needle) {
  testing::ExpectInvalidArgument(f, {needle});
}

TEST(DenseQp, ConstructorValidates) {
  ExpectThrowWith([] { DenseQp(0, 1); }, "DenseQp.n must be >= 1, got 0");
  ExpectThrowWith([] { DenseQp(2, -1); }, "DenseQp.m must be >= 0, got -1");
  QpSettings s;
  s.tolerance = 0;
  ExpectThrowWith([&] { DenseQp(2, 1, s); }, "QpSettings.tolerance must be finite and > 0, got 0");
  s.tolerance = kNaN;
  ExpectThrowWith([&] { DenseQp(2, 1, s); }, "QpSettings.tolerance");
  s = {};
  s.max_iterations = -1;
  ExpectThrowWith([&] { DenseQp(2, 1, s); }, "QpSettings.max_iterations must be >= 0 (0: automatic), got -1");
  s = {};
  s.dependence_tolerance = 1;
  ExpectThrowWith([&] { DenseQp(2, 1, s); }, "QpSettings.dependence_tolerance must be in (0, 1), got 1");
  DenseQp qp(3, 0);
  EXPECT_EQ(qp.n(), 3);
  EXPECT_EQ(qp.m(), 0);
  EXPECT_EQ(qp.result().x.size(), 3);
  EXPECT_TRUE(qp.result().x.isZero());
}

TEST(DenseQp, Unconstrained) {
  QpRng rng(1);
  for (int t = 0; t < 50; ++t) {
    const int n = rng.Int(1, 30);
    QpProblem P;
    P.H = testing::RandomSpd(n, rng, 4);
    P.g = rng.NormalVector(n);
    P.lb = Eigen::VectorXd::Constant(n, -kInf);
    P.ub = Eigen::VectorXd::Constant(n, kInf);
    P.C.resize(0, n);
    DenseQp qp(n, 0);
    ASSERT_EQ(P.SolveWith(qp), QpStatus::kSolved);
    const Eigen::VectorXd x = -P.H.llt().solve(P.g);
    EXPECT_LT((qp.result().x - x).norm(), 1e-9 * (1 + x.norm()));
    EXPECT_EQ(qp.result().iterations, 0);
    EXPECT_EQ(qp.result().num_active, 0);
    EXPECT_TRUE(qp.result().z_bounds.isZero());
    EXPECT_TRUE(CheckKkt(P, qp.result()));
    // m = 0 also accepts an empty 0 x 0 C.
    ASSERT_EQ(qp.Solve(P.H, P.g, P.lb, P.ub, Eigen::MatrixXd(), Eigen::VectorXd(), Eigen::VectorXd()), QpStatus::kSolved);
  }
}

TEST(DenseQp, BoxProjection) {
  // min 1/2 |x - y|^2 on a box: x = clip(y), z = y - x.
  QpRng rng(2);
  for (int t = 0; t < 200; ++t) {
    const int n = rng.Int(1, 12);
    const Eigen::VectorXd y = 2 * rng.NormalVector(n);
    QpProblem P;
    P.H = Eigen::MatrixXd::Identity(n, n);
    P.g = -y;
    P.lb = -rng.NormalVector(n).cwiseAbs();
    P.ub = rng.NormalVector(n).cwiseAbs();
    for (int j = 0; j < n; ++j) {
      if (rng.Chance(0.2)) P.lb[j] = -kInf;
      if (rng.Chance(0.2)) P.ub[j] = kInf;
    }
    P.C.resize(0, n);
    const QpResult r = SolveOnce(P);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    const Eigen::VectorXd x = y.cwiseMax(P.lb).cwiseMin(P.ub);
    EXPECT_LT((r.x - x).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((r.z_bounds - (y - x)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_TRUE(CheckKkt(P, r));
  }
}

TEST(DenseQp, HalfspaceAndEqualityClosedForms) {
  QpRng rng(3);
  for (int t = 0; t < 200; ++t) {
    const int n = rng.Int(1, 10);
    const Eigen::VectorXd y = rng.NormalVector(n), a = rng.NormalVector(n);
    const double b = rng.Normal();
    QpProblem P;
    P.H = Eigen::MatrixXd::Identity(n, n);
    P.g = -y;
    P.lb = Eigen::VectorXd::Constant(n, -kInf);
    P.ub = Eigen::VectorXd::Constant(n, kInf);
    P.C = a.transpose();
    // a^T x >= b: x = y + max(0, b - a^T y) a / |a|^2, z = -max(0, .)/|a|^2.
    P.l = Eigen::VectorXd::Constant(1, b);
    P.u = Eigen::VectorXd::Constant(1, kInf);
    const double lam = std::max(0.0, b - a.dot(y)) / a.squaredNorm();
    QpResult r = SolveOnce(P);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LT((r.x - (y + lam * a)).norm(), 1e-12 * (1 + y.norm()));
    EXPECT_NEAR(r.z_constraints[0], -lam, 1e-12 * (1 + lam));
    // The same as an upper side: -a^T x <= -b.
    P.C = -a.transpose();
    P.l[0] = -kInf;
    P.u[0] = -b;
    r = SolveOnce(P);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LT((r.x - (y + lam * a)).norm(), 1e-12 * (1 + y.norm()));
    EXPECT_NEAR(r.z_constraints[0], lam, 1e-12 * (1 + lam));
    // Equality a^T x = b: x = y + (b - a^T y) a / |a|^2, z of either sign.
    P.C = a.transpose();
    P.l[0] = P.u[0] = b;
    const double mu = (b - a.dot(y)) / a.squaredNorm();
    r = SolveOnce(P);
    ASSERT_EQ(r.status, QpStatus::kSolved);
    EXPECT_LT((r.x - (y + mu * a)).norm(), 1e-12 * (1 + y.norm()));
    EXPECT_NEAR(r.z_constraints[0], -mu, 1e-12 * (1 + std::abs(mu)));
    EXPECT_TRUE(CheckKkt(P, r));
  }
}

TEST(DenseQp, FixedVariablesAndEqualityBounds) {
  QpRng rng(4);
  for (int t = 0; t < 200; ++t) {
    const int n = rng.Int(2, 8), m = rng.Int(0, 6);
    FeasibleOptions o;
    o.p_equality = 0.3;
    const QpProblem P = RandomFeasibleQp(n, m, rng, o);
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, r)) << Describe(P);
    for (int j = 0; j < n; ++j) {
      if (P.lb[j] == P.ub[j]) {
        EXPECT_NEAR(r.x[j], P.lb[j], 1e-12 * (1 + std::abs(P.lb[j])));
      }
    }
    for (int i = 0; i < m; ++i) {
      if (P.l[i] == P.u[i]) {
        EXPECT_NEAR(P.C.row(i).dot(r.x), P.l[i], 1e-10 * (P.C.row(i).norm() + std::abs(P.l[i])));
      }
    }
  }
}

// ---------------------------------------------------------------- random, KKT

TEST(DenseQp, RandomFeasibleKkt) {
  QpRng rng(10);
  int solved = 0, active = 0;
  for (int t = 0; t < Scaled(3000); ++t) {
    const int n = rng.Int(1, 12), m = rng.Int(0, 3 * n);
    FeasibleOptions o;
    o.log10_cond = rng.Uniform(0, 6);
    const QpProblem P = RandomFeasibleQp(n, m, rng, o);
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, r)) << "problem " << t << "\n" << Describe(P);
    ++solved;
    active += r.num_active;
  }
  EXPECT_EQ(solved, Scaled(3000));
  EXPECT_GT(active, Scaled(3000));  // the optimum is typically constrained
}

TEST(DenseQp, RandomDegenerateKkt) {
  // Duplicate, parallel, negated, linearly combined and zero rows, many
  // constraints through the same point, equalities.
  QpRng rng(11);
  for (int t = 0; t < Scaled(3000); ++t) {
    const int n = rng.Int(1, 10), m = rng.Int(1, 4 * n + 4);
    FeasibleOptions o;
    o.p_degenerate = rng.Uniform(0.2, 0.8);
    o.p_active = rng.Uniform(0.3, 0.9);
    o.p_equality = rng.Uniform(0, 0.2);
    const QpProblem P = RandomFeasibleQp(n, m, rng, o);
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, r)) << "problem " << t << "\n" << Describe(P);
  }
}

TEST(DenseQp, MediumAndLargeKkt) {
  QpRng rng(12);
  for (int t = 0; t < Scaled(120); ++t) {
    const int n = t % 12 != 11 ? rng.Int(10, 60) : 100;
    const int m = t % 12 != 11 ? rng.Int(0, 3 * n) : 300;
    FeasibleOptions o;
    o.log10_cond = rng.Uniform(0, 4);
    o.p_degenerate = rng.Chance(0.3) ? 0.3 : 0.0;
    o.p_equality = rng.Uniform(0, 0.05);
    const QpProblem P = RandomFeasibleQp(n, m, rng, o);
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, r)) << "problem " << t << " n=" << n << " m=" << m;
  }
}

TEST(DenseQp, IllConditionedAndBadlyScaled) {
  // cond(H) up to 1e11, rows scaled over 12 decades, degenerate rows and
  // equalities: still solved, KKT to a looser 1e-6.
  QpRng rng(14);
  for (int t = 0; t < Scaled(3000); ++t) {
    const int n = rng.Int(1, t % 10 == 0 ? 40 : 10), m = rng.Int(0, 3 * n);
    FeasibleOptions o;
    o.log10_cond = rng.Uniform(6, 11);
    o.p_equality = rng.Uniform(0, 0.3);
    o.p_degenerate = rng.Uniform(0, 0.6);
    QpProblem P = RandomFeasibleQp(n, m, rng, o);
    for (int i = 0; i < m; ++i) {
      const double s = std::pow(10.0, rng.Uniform(-6, 6));
      P.C.row(i) *= s;
      P.l[i] *= s;
      P.u[i] *= s;
    }
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, r, 1e-6)) << "problem " << t << "\n" << Describe(P);
  }
}

TEST(DenseQp, ConsistentDependentConstraintAfterRoundingDrift) {
  // Feasible by construction, found by a stress run: cond(H) ~ 1e9, row 2 is
  // 13.8 x row 1 (parallel), row 0 tiny. With n = 4 constraints in the
  // working set a further row looks violated only through rounding drift in
  // x; it is dependent with no constraint to drop, but consistent with the
  // working set (its exact slack there is ~0), so this is not infeasibility.
  QpProblem P;
  P.H.resize(4, 4);
  P.H << 28743564.143023349, -27249510.02624917, -72046966.203353733, 69264.83986351639,  //
      -27249510.02624917, 25923505.566334803, 67587124.593020156, 3112488.0727913044,     //
      -72046966.203353733, 67587124.593020156, 186258780.04845104, -25354595.930812709,   //
      69264.83986351639, 3112488.0727913044, -25354595.930812709, 111885241.34874427;
  P.g.resize(4);
  P.g << 94673561.419797689, -104742833.44423348, -118534586.95262997, -527488906.9642331;
  P.lb.resize(4);
  P.lb << -kInf, -1.2596185613498752, -0.49473540812974431, -kInf;
  P.ub.resize(4);
  P.ub << -2.1480593848600558, -1.2596185613498752, kInf, 1.459088353251355;
  P.C.resize(3, 4);
  P.C << -2.4268834717766838e-06, 2.1735430290935736e-06, 1.0033971608076426e-06, -1.5849513538731625e-06,  //
      -2020.8943664082146, -1956.7376768389104, 0.31121100877618529, -1721.1940861068306,                   //
      -27802.849831127478, -26920.201615858357, 4.281546372053266, -23679.664559264016;
  P.l = Eigen::Vector3d(-4.8060029449982875e-06, 584.8031080116358, 59078.517136311479);
  P.u = Eigen::Vector3d(6.8674577646036376e-06, kInf, 59078.517136311479);
  const QpResult r = SolveOnce(P);
  EXPECT_TRUE(CheckKkt(P, r, 1e-6)) << Describe(P);
}

TEST(DenseQp, ScaleInvariance) {
  // Scaling the objective or the constraint rows leaves x unchanged.
  QpRng rng(13);
  for (int t = 0; t < 200; ++t) {
    const int n = rng.Int(1, 8), m = rng.Int(0, 12);
    QpProblem P = RandomFeasibleQp(n, m, rng);
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, r));
    for (double s : {1e-6, 1e6}) {
      QpProblem Q = P;
      Q.H *= s;
      Q.g *= s;
      Q.C *= 1 / s;
      Q.l *= 1 / s;
      Q.u *= 1 / s;
      const QpResult rs = SolveOnce(Q);
      ASSERT_TRUE(CheckKkt(Q, rs)) << "scale " << s;
      EXPECT_LT((rs.x - r.x).norm(), 1e-7 * (1 + r.x.norm())) << "scale " << s;
    }
  }
}

// ---------------------------------------------------------------- oracle

// Sensitivity of the optimal value to relative perturbations of the
// constraint data at the feasibility tolerance: sum |z_i| (|c_i| + |b_i|),
// b_i the active side. Tolerance-level differences in feasibility move the
// objective by about tolerance * this; it is huge only for ill-posed
// (nearly infeasible, nearly dependent) problems.
double Sensitivity(const QpProblem& P, const QpResult& r) {
  double s = 0;
  for (int j = 0; j < P.n(); ++j) {
    const double z = r.z_bounds[j];
    if (z != 0) s += std::abs(z) * (1 + std::abs(z > 0 ? P.ub[j] : P.lb[j]));
  }
  for (int i = 0; i < P.m(); ++i) {
    const double z = r.z_constraints[i];
    if (z != 0) s += std::abs(z) * (P.C.row(i).norm() + std::abs(z > 0 ? P.u[i] : P.l[i]));
  }
  return s;
}

TEST(DenseQp, MatchesExhaustiveEnumeration) {
  QpRng rng(20);
  int well_posed = 0, ill_posed = 0, close = 0, infeasible = 0, borderline = 0;
  long candidates = 0;
  for (int t = 0; t < Scaled(4000); ++t) {
    const int n = rng.Int(1, 4), m = rng.Int(0, 6);
    QpProblem P;
    if (t % 3 == 0) {
      P = RandomGeneralQp(n, m, rng);
    } else {
      FeasibleOptions o;
      o.p_degenerate = t % 3 == 2 ? 0.5 : 0.0;
      o.p_equality = 0.15;
      o.log10_cond = rng.Uniform(0, 4);
      P = RandomFeasibleQp(n, m, rng, o);
    }
    const OracleResult oracle = EnumerateActiveSets(P);
    candidates += oracle.candidates;
    const QpResult r = SolveOnce(P);
    const std::string what = "problem " + std::to_string(t) + "\n" + Describe(P);
    if (oracle.feasible && r.status == QpStatus::kSolved) {
      ASSERT_TRUE(CheckKkt(P, r)) << what;
      const double f_tol = 1e-8 * (1 + std::abs(oracle.objective)), sens = Sensitivity(P, r);
      const Eigen::VectorXd dx = r.x - oracle.x;
      // Both points are feasible and optimal to the tolerance: the objective
      // may differ by about tolerance * sensitivity, x accordingly (strong
      // convexity: |dx|_H^2 <= 2 (f(x) - f*) + O(tolerance * sensitivity)).
      EXPECT_NEAR(r.objective, oracle.objective, f_tol + 1e-8 * sens) << what;
      if (dx.norm() <= 1e-6 * (1 + oracle.x.norm())) {
        ++close;
      } else {
        EXPECT_LE(dx.dot(P.H * dx), 4 * (f_tol + 1e-8 * sens)) << what;
      }
      (sens <= 1e3 * (1 + std::abs(oracle.objective)) ? well_posed : ill_posed) += 1;
    } else if (!oracle.feasible && r.status == QpStatus::kPrimalInfeasible) {
      ++infeasible;
      ASSERT_TRUE(CheckInfeasible(P, r)) << what;
    } else {
      // They may disagree only at the edge of feasibility: the verdict must
      // be the oracle's under a slightly looser or tighter tolerance.
      ++borderline;
      if (r.status == QpStatus::kSolved) {
        ASSERT_TRUE(CheckKkt(P, r)) << what;
        EXPECT_TRUE(EnumerateActiveSets(P, 1e-7).feasible) << what;
      } else {
        ASSERT_TRUE(CheckInfeasible(P, r)) << what;
        EXPECT_FALSE(EnumerateActiveSets(P, 1e-11).feasible) << what;
      }
    }
  }
  EXPECT_GT(well_posed, Scaled(2800));
  EXPECT_GE(close, well_posed + ill_posed - Scaled(20));  // x agrees to 1e-6 almost always
  EXPECT_LE(ill_posed, Scaled(40));
  EXPECT_LE(borderline, Scaled(12));
  EXPECT_GT(infeasible, Scaled(130));
  RecordProperty("oracle_candidates", std::to_string(candidates));
  RecordProperty("ill_posed", ill_posed);
  RecordProperty("borderline", borderline);
  RecordProperty("x_not_close", well_posed + ill_posed - close);
}

// ---------------------------------------------------------------- infeasible

TEST(DenseQp, SimpleInfeasible) {
  // x1 >= 1 and x1 <= 0 as two rows of C.
  {
    QpProblem P;
    P.H = Eigen::Matrix2d::Identity();
    P.g = Eigen::Vector2d(0.3, -0.2);
    P.lb = Eigen::Vector2d::Constant(-kInf);
    P.ub = Eigen::Vector2d::Constant(kInf);
    P.C.resize(2, 2);
    P.C << 1, 0, 1, 0;
    P.l = Eigen::Vector2d(1, -kInf);
    P.u = Eigen::Vector2d(kInf, 0);
    const QpResult r = SolveOnce(P);
    EXPECT_TRUE(CheckInfeasible(P, r, 0.5));
    EXPECT_NEAR(std::abs(r.z_constraints[0]), 1.0, 1e-12);
    EXPECT_NEAR(r.z_constraints[0], -r.z_constraints[1], 1e-12);
  }
  // Box [0, 1]^n and sum x >= n + 0.5.
  for (int n = 1; n <= 6; ++n) {
    QpProblem P;
    P.H = Eigen::MatrixXd::Identity(n, n);
    P.g = Eigen::VectorXd::Ones(n);
    P.lb = Eigen::VectorXd::Zero(n);
    P.ub = Eigen::VectorXd::Ones(n);
    P.C = Eigen::MatrixXd::Ones(1, n);
    P.l = Eigen::VectorXd::Constant(1, n + 0.5);
    P.u = Eigen::VectorXd::Constant(1, kInf);
    EXPECT_TRUE(CheckInfeasible(P, SolveOnce(P), 0.4)) << n;
  }
  // Conflicting equalities x1 + x2 = 1, 2 x1 + 2 x2 = 3.
  {
    QpProblem P;
    P.H = Eigen::Matrix2d::Identity();
    P.g = Eigen::Vector2d::Zero();
    P.lb = Eigen::Vector2d::Constant(-kInf);
    P.ub = Eigen::Vector2d::Constant(kInf);
    P.C.resize(2, 2);
    P.C << 1, 1, 2, 2;
    P.l = P.u = Eigen::Vector2d(1, 3);
    EXPECT_TRUE(CheckInfeasible(P, SolveOnce(P), 0.1));
  }
  // A zero row with 0 outside [l, u].
  {
    QpProblem P;
    P.H = Eigen::Matrix2d::Identity();
    P.g = Eigen::Vector2d(1, 1);
    P.lb = Eigen::Vector2d::Constant(-kInf);
    P.ub = Eigen::Vector2d::Constant(kInf);
    P.C = Eigen::MatrixXd::Zero(2, 2);
    P.C(0, 0) = 1;
    P.l = Eigen::Vector2d(-1, 0.5);
    P.u = Eigen::Vector2d(1, kInf);
    const QpResult r = SolveOnce(P);
    EXPECT_TRUE(CheckInfeasible(P, r, 0.4));
    EXPECT_EQ(r.z_constraints[1], -1.0);
  }
}

TEST(DenseQp, RandomInfeasible) {
  QpRng rng(30);
  for (int t = 0; t < Scaled(2000); ++t) {
    const int kind = t % 4;
    const int n = rng.Int(1, t % 6 != 5 ? 10 : 50), m = rng.Int(0, 2 * n);
    FeasibleOptions o;
    o.p_degenerate = rng.Chance(0.3) ? 0.3 : 0.0;
    const QpProblem P = RandomInfeasibleQp(n, m, kind, rng, o);
    const QpResult r = SolveOnce(P);
    ASSERT_TRUE(CheckInfeasible(P, r)) << "problem " << t << " kind " << kind << "\n" << Describe(P);
  }
}

// ---------------------------------------------------------------- warm start

// A slowly varying sequence: everything drifts smoothly with t, and every
// problem stays feasible (the constraints hold at a drifting point x0(t)).
struct Drifting {
  QpProblem base, dC;
  Eigen::VectorXd x0, dx, dtarget, target, slack_l, slack_u, bslack_l, bslack_u;
  QpProblem At(double t) const {
    QpProblem P = base;
    const Eigen::VectorXd x = x0 + t * dx;
    P.C = base.C + t * dC.C;
    P.g = -P.H * (target + t * dtarget);
    for (int i = 0; i < P.m(); ++i) {
      const double a = P.C.row(i).dot(x);
      P.l[i] = std::isfinite(base.l[i]) ? a - slack_l[i] : -kInf;
      P.u[i] = std::isfinite(base.u[i]) ? a + slack_u[i] : kInf;
    }
    for (int j = 0; j < P.n(); ++j) {
      P.lb[j] = std::isfinite(base.lb[j]) ? x[j] - bslack_l[j] : -kInf;
      P.ub[j] = std::isfinite(base.ub[j]) ? x[j] + bslack_u[j] : kInf;
    }
    return P;
  }
};

Drifting MakeDrifting(int n, int m, QpRng& rng) {
  Drifting D;
  D.base = RandomFeasibleQp(n, m, rng);
  D.dC.C = 0.02 * rng.NormalMatrix(m, n);
  D.x0 = rng.NormalVector(n);
  D.dx = 0.02 * rng.NormalVector(n);
  D.target = D.x0 + 3 * rng.NormalVector(n);
  D.dtarget = 0.05 * rng.NormalVector(n);
  auto slacks = [&](int k) {
    Eigen::VectorXd s(k);
    for (int i = 0; i < k; ++i) s[i] = rng.Chance(0.3) ? 0.0 : rng.Exponential();
    return s;
  };
  D.slack_l = slacks(m);
  D.slack_u = slacks(m);
  D.bslack_l = slacks(n);
  D.bslack_u = slacks(n);
  for (int i = 0; i < m; ++i) {
    if (D.base.l[i] == D.base.u[i]) D.base.l[i] = -kInf;  // no equalities here
  }
  return D;
}

TEST(DenseQp, WarmStartMatchesColdWithFewerIterations) {
  QpRng rng(40);
  long warm_iterations = 0, cold_iterations = 0, reused = 0;
  for (int seq = 0; seq < Scaled(40); ++seq) {
    const int n = rng.Int(2, 30), m = rng.Int(1, 3 * n);
    const Drifting D = MakeDrifting(n, m, rng);
    DenseQp warm(n, m);
    QpSettings cold_settings;
    cold_settings.warm_start = false;
    DenseQp cold(n, m, cold_settings);
    for (int k = 0; k < 30; ++k) {
      const QpProblem P = D.At(k);
      P.SolveWith(warm);
      P.SolveWith(cold);
      ASSERT_TRUE(CheckKkt(P, warm.result())) << "seq " << seq << " step " << k;
      ASSERT_TRUE(CheckKkt(P, cold.result())) << "seq " << seq << " step " << k;
      EXPECT_LT((warm.result().x - cold.result().x).norm(), 1e-7 * (1 + cold.result().x.norm()));
      EXPECT_EQ(cold.result().num_warm_start, 0);
      if (k > 0) {
        warm_iterations += warm.result().iterations;
        cold_iterations += cold.result().iterations;
        reused += warm.result().num_warm_start;
      }
    }
  }
  EXPECT_LT(warm_iterations, cold_iterations / 3) << warm_iterations << " vs " << cold_iterations;
  EXPECT_GT(reused, 0);
}

TEST(DenseQp, WarmStartSurvivesUnrelatedProblems) {
  // The stored active set is only a hint: a warm start from a different
  // problem (wrong set, dependent rows, vanished sides) still gives the
  // cold-start answer, and ResetWarmStart() forgets it.
  QpRng rng(41);
  for (int t = 0; t < Scaled(400); ++t) {
    const int n = rng.Int(1, 10), m = rng.Int(0, 12);
    DenseQp warm(n, m);
    for (int k = 0; k < 4; ++k) {
      FeasibleOptions o;
      o.p_degenerate = 0.3;
      o.p_equality = 0.1;
      if (k == 2 && m >= 2) {
        // An infeasible problem in between: the stored set is kept.
        const QpProblem Q = RandomInfeasibleQp(n, m - 2, 0, rng, o);
        Q.SolveWith(warm);
        ASSERT_TRUE(CheckInfeasible(Q, warm.result()));
        continue;
      }
      const QpProblem P = RandomFeasibleQp(n, m, rng, o);
      P.SolveWith(warm);
      const QpResult cold = SolveOnce(P);
      ASSERT_TRUE(CheckKkt(P, warm.result())) << "t " << t << " k " << k;
      EXPECT_LT((warm.result().x - cold.x).norm(), 1e-7 * (1 + cold.x.norm()));
      if (rng.Chance(0.3)) {
        warm.ResetWarmStart();
        P.SolveWith(warm);
        EXPECT_EQ(warm.result().num_warm_start, 0);
        EXPECT_EQ(warm.result().iterations, cold.iterations);
      }
    }
  }
}

TEST(DenseQp, WarmStartSameProblemNeedsNoIterations) {
  QpRng rng(42);
  for (int t = 0; t < 200; ++t) {
    const int n = rng.Int(1, 20), m = rng.Int(0, 40);
    const QpProblem P = RandomFeasibleQp(n, m, rng);
    DenseQp qp(n, m);
    P.SolveWith(qp);
    ASSERT_TRUE(CheckKkt(P, qp.result()));
    const Eigen::VectorXd x = qp.result().x;
    const int active = qp.result().num_active;
    P.SolveWith(qp);
    ASSERT_TRUE(CheckKkt(P, qp.result()));
    EXPECT_EQ(qp.result().num_warm_start, active);
    EXPECT_EQ(qp.result().iterations, 0);
    EXPECT_LT((qp.result().x - x).norm(), 1e-10 * (1 + x.norm()));
  }
}

// ---------------------------------------------------------------- failures

QpProblem SmallProblem() {
  QpProblem P;
  P.H = (Eigen::Matrix3d() << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2).finished();
  P.g = Eigen::Vector3d(-1, 2, -3);
  P.lb = Eigen::Vector3d(-1, -kInf, 0);
  P.ub = Eigen::Vector3d(1, 2, kInf);
  P.C = (Eigen::MatrixXd(2, 3) << 1, 1, 1, 1, -1, 0).finished();
  P.l = Eigen::Vector2d(0.5, -kInf);
  P.u = Eigen::Vector2d(kInf, 0.25);
  return P;
}

TEST(DenseQp, InvalidInputs) {
  const QpProblem good = SmallProblem();
  DenseQp qp(3, 2);
  ASSERT_TRUE(CheckKkt(good, (good.SolveWith(qp), qp.result())));
  const Eigen::VectorXd x_good = qp.result().x;
  std::vector<std::pair<std::string, std::function<void(QpProblem&)>>> mutations = {
      {"H rows", [](QpProblem& P) { P.H = Eigen::MatrixXd::Identity(2, 3); }},
      {"H size", [](QpProblem& P) { P.H = Eigen::MatrixXd::Identity(4, 4); }},
      {"g size", [](QpProblem& P) { P.g = Eigen::VectorXd::Zero(2); }},
      {"lb size", [](QpProblem& P) { P.lb = Eigen::VectorXd::Zero(4); }},
      {"ub size", [](QpProblem& P) { P.ub = Eigen::VectorXd::Zero(1); }},
      {"C rows", [](QpProblem& P) { P.C = Eigen::MatrixXd::Zero(3, 3); }},
      {"C cols", [](QpProblem& P) { P.C = Eigen::MatrixXd::Zero(2, 2); }},
      {"l size", [](QpProblem& P) { P.l = Eigen::VectorXd::Zero(3); }},
      {"u size", [](QpProblem& P) { P.u = Eigen::VectorXd::Zero(0); }},
      {"H NaN", [](QpProblem& P) { P.H(1, 1) = kNaN; }},
      {"H inf", [](QpProblem& P) { P.H(0, 2) = P.H(2, 0) = kInf; }},
      {"H asymmetric", [](QpProblem& P) { P.H(0, 1) += 1e-6; }},
      {"g NaN", [](QpProblem& P) { P.g[2] = kNaN; }},
      {"g inf", [](QpProblem& P) { P.g[0] = -kInf; }},
      {"C NaN", [](QpProblem& P) { P.C(1, 2) = kNaN; }},
      {"C inf", [](QpProblem& P) { P.C(0, 0) = kInf; }},
      {"lb NaN", [](QpProblem& P) { P.lb[0] = kNaN; }},
      {"ub NaN", [](QpProblem& P) { P.ub[1] = kNaN; }},
      {"l NaN", [](QpProblem& P) { P.l[0] = kNaN; }},
      {"u NaN", [](QpProblem& P) { P.u[1] = kNaN; }},
      {"lb > ub", [](QpProblem& P) { P.lb[0] = 1.5; }},
      {"l > u", [](QpProblem& P) { P.l[1] = 1.0; }},
      {"lb = +inf", [](QpProblem& P) { P.lb[2] = kInf, P.ub[2] = kInf; }},
      {"ub = -inf", [](QpProblem& P) { P.ub[1] = -kInf, P.lb[1] = -kInf; }},
      {"l = +inf", [](QpProblem& P) { P.l[0] = kInf; }},
      {"u = -inf", [](QpProblem& P) { P.u[1] = -kInf, P.l[1] = -kInf; }},
  };
  for (const auto& [name, mutate] : mutations) {
    QpProblem P = good;
    mutate(P);
    EXPECT_EQ(P.SolveWith(qp), QpStatus::kInvalidInput) << name;
    EXPECT_EQ(qp.result().status, QpStatus::kInvalidInput) << name;
    EXPECT_EQ(qp.result().x, x_good) << name << ": x keeps the previous solution";
    EXPECT_TRUE(qp.result().z_bounds.isZero()) << name;
    EXPECT_TRUE(qp.result().z_constraints.isZero()) << name;
    EXPECT_FALSE(qp.result().ok());
  }
  // The state survives: the next valid solve warm-starts as usual.
  good.SolveWith(qp);
  EXPECT_TRUE(CheckKkt(good, qp.result()));
  EXPECT_EQ(qp.result().iterations, 0);
  // Small asymmetry (rounding) is accepted.
  QpProblem P = good;
  P.H(0, 1) += 1e-14;
  EXPECT_TRUE(CheckKkt(P, (P.SolveWith(qp), qp.result())));
  // Before any valid solve, x is zero.
  DenseQp fresh(3, 2);
  QpProblem bad = good;
  bad.g[0] = kNaN;
  EXPECT_EQ(bad.SolveWith(fresh), QpStatus::kInvalidInput);
  EXPECT_TRUE(fresh.result().x.isZero());
}

TEST(DenseQp, NonConvex) {
  const QpProblem good = SmallProblem();
  DenseQp qp(3, 2);
  good.SolveWith(qp);
  const Eigen::VectorXd x_good = qp.result().x;
  for (int k = 0; k < 4; ++k) {
    QpProblem P = good;
    if (k == 0) P.H = Eigen::Vector3d(1, -1, 2).asDiagonal();                                  // indefinite
    if (k == 1) P.H.setZero();                                                                  // zero
    if (k == 2) P.H = Eigen::Vector3d(1, 1, 0).asDiagonal();                                   // singular
    if (k == 3) P.H = Eigen::Matrix3d::Identity() - Eigen::Matrix3d::Constant(1.0 / 3);              // singular, dense
    P.lb[0] = 0.25;  // the previous x_0 is projected onto the new box
    EXPECT_EQ(P.SolveWith(qp), QpStatus::kNonConvex) << k;
    EXPECT_TRUE(qp.result().x.allFinite());
    EXPECT_EQ(qp.result().x[0], std::max(x_good[0], 0.25));
    EXPECT_EQ(qp.result().x.tail(2), x_good.tail(2));
  }
}

TEST(DenseQp, MaxIterations) {
  QpRng rng(50);
  int hit = 0;
  for (int t = 0; t < 100; ++t) {
    const int n = rng.Int(3, 20), m = rng.Int(n, 3 * n);
    const QpProblem P = RandomFeasibleQp(n, m, rng);
    const QpResult full = SolveOnce(P);
    ASSERT_TRUE(CheckKkt(P, full));
    if (full.iterations < 2) continue;
    QpSettings s;
    s.max_iterations = full.iterations - 1;
    const QpResult r = SolveOnce(P, s);
    EXPECT_EQ(r.status, QpStatus::kMaxIterations);
    EXPECT_EQ(r.iterations, s.max_iterations);
    EXPECT_TRUE(r.x.allFinite());
    EXPECT_TRUE(((r.x - P.lb).array() >= 0).all() && ((P.ub - r.x).array() >= 0).all());
    ++hit;
  }
  EXPECT_GT(hit, 50);
}

TEST(DenseQp, NearlyParallelConstraints) {
  // Two nearly parallel constraints meeting at a vertex, the optimum: an
  // ill-conditioned working set, still exact.
  // (With a feasibility tolerance above eps^2 the second constraint would be
  // satisfied to tolerance already with the first alone, x off by eps / 2.)
  for (double eps : {1e-2, 1e-4, 1e-6}) {
    QpSettings settings;
    settings.tolerance = std::min(1e-9, 0.01 * eps * eps);
    QpProblem P;
    P.H = Eigen::Matrix2d::Identity();
    P.g = Eigen::Vector2d(0.5 * eps, 1);  // -g inside the narrow normal cone at 0
    P.lb = Eigen::Vector2d::Constant(-kInf);
    P.ub = Eigen::Vector2d::Constant(kInf);
    P.C.resize(2, 2);
    P.C << eps, 1, -eps, 1;  // y >= -eps x and y >= eps x
    P.l = Eigen::Vector2d(0, 0);
    P.u = Eigen::Vector2d(kInf, kInf);
    const QpResult r = SolveOnce(P, settings);
    ASSERT_TRUE(CheckKkt(P, r)) << eps;
    EXPECT_EQ(r.num_active, 2);
    EXPECT_LT(r.x.norm(), 1e-12);
    EXPECT_NEAR(r.z_constraints[0], -0.75, 1e-9);
    EXPECT_NEAR(r.z_constraints[1], -0.25, 1e-9);
  }
}

}  // namespace
}  // namespace tvcbf
