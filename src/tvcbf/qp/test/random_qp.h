#pragma once
// Random QP instances for the dense QP tests and benchmark (test-only code).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include "tvcbf/qp/dense_qp.h"

namespace tvcbf {
namespace testing {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct QpProblem {
  Eigen::MatrixXd H;
  Eigen::VectorXd g, lb, ub;
  Eigen::MatrixXd C;
  Eigen::VectorXd l, u;
  int n() const { return static_cast<int>(g.size()); }
  int m() const { return static_cast<int>(l.size()); }
  QpStatus SolveWith(DenseQp& qp) const { return qp.Solve(H, g, lb, ub, C, l, u); }
};

class QpRng {
 public:
  explicit QpRng(std::uint64_t seed) : gen_(seed) {}
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen_); }
  double Normal() { return std::normal_distribution<double>(0.0, 1.0)(gen_); }
  double Exponential() { return std::exponential_distribution<double>(1.0)(gen_); }
  int Int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(gen_); }  // inclusive
  bool Chance(double p) { return Uniform(0, 1) < p; }
  Eigen::VectorXd NormalVector(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = Normal();
    return v;
  }
  Eigen::MatrixXd NormalMatrix(int r, int c) {
    Eigen::MatrixXd A(r, c);
    for (int j = 0; j < c; ++j) {
      for (int i = 0; i < r; ++i) A(i, j) = Normal();
    }
    return A;
  }
  std::mt19937_64& engine() { return gen_; }

 private:
  std::mt19937_64 gen_;
};

// Symmetric positive definite, eigenvalues log-uniform over 10^[0, log10_cond]
// times a random overall scale in 10^[-1, 1].
inline Eigen::MatrixXd RandomSpd(int n, QpRng& rng, double log10_cond) {
  const Eigen::MatrixXd A = rng.NormalMatrix(n, n);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  Eigen::VectorXd ev(n);
  for (int i = 0; i < n; ++i) ev[i] = std::pow(10.0, rng.Uniform(0, log10_cond));
  const double scale = std::pow(10.0, rng.Uniform(-1, 1));
  Eigen::MatrixXd H = scale * Q * ev.asDiagonal() * Q.transpose();
  return 0.5 * (H + H.transpose());
}

struct FeasibleOptions {
  double log10_cond = 3;        // conditioning of H
  double p_active = 0.4;        // a finite side passes through x0
  double p_equality = 0.08;     // a row (or a bound) is an equality
  double p_degenerate = 0.0;    // a row is a duplicate / parallel / combination / zero row
  double p_free_side = 0.3;     // a side is infinite
};

// Bounds lo <= v <= hi around the value v0 at the feasible point.
inline std::pair<double, double> RandomSides(double v0, double scale, const FeasibleOptions& o, QpRng& rng) {
  if (rng.Chance(o.p_equality)) return {v0, v0};
  auto slack = [&] { return rng.Chance(o.p_active) ? 0.0 : scale * rng.Exponential(); };
  double lo = v0 - slack(), hi = v0 + slack();
  if (rng.Chance(o.p_free_side)) lo = -kInf;
  if (rng.Chance(o.p_free_side)) hi = kInf;
  return {lo, hi};
}

// A feasible problem: every constraint holds at a random point x0; the
// unconstrained minimiser is pulled away from x0 so that many constraints are
// active at the optimum. With p_degenerate > 0, rows repeat earlier rows
// (duplicates, scaled/negated parallels with their own offsets, combinations
// of two rows) or are zero.
inline QpProblem RandomFeasibleQp(int n, int m, QpRng& rng, const FeasibleOptions& o = {}) {
  QpProblem P;
  const Eigen::VectorXd x0 = rng.NormalVector(n);
  P.H = RandomSpd(n, rng, o.log10_cond);
  const Eigen::VectorXd target = x0 + 3.0 * rng.NormalVector(n);
  P.g = -P.H * target;
  P.lb.resize(n);
  P.ub.resize(n);
  for (int j = 0; j < n; ++j) {
    FeasibleOptions ob = o;
    ob.p_free_side = std::max(o.p_free_side, 0.5);
    std::tie(P.lb[j], P.ub[j]) = RandomSides(x0[j], 1.0, ob, rng);
  }
  P.C.resize(m, n);
  P.l.resize(m);
  P.u.resize(m);
  for (int i = 0; i < m; ++i) {
    Eigen::VectorXd c;
    if (i > 0 && rng.Chance(o.p_degenerate)) {
      const int k = rng.Int(0, i - 1), k2 = rng.Int(0, i - 1);
      switch (rng.Int(0, 4)) {
        case 0:  // exact duplicate, same sides
          P.C.row(i) = P.C.row(k);
          P.l[i] = P.l[k];
          P.u[i] = P.u[k];
          continue;
        case 1: c = P.C.row(k).transpose() * (rng.Chance(0.5) ? -1.0 : 1.0) * rng.Uniform(0.2, 5); break;
        case 2: c = P.C.row(k).transpose(); break;  // parallel, own offsets
        case 3: c = rng.Uniform(-2, 2) * P.C.row(k).transpose() + rng.Uniform(-2, 2) * P.C.row(k2).transpose(); break;
        default:
          P.C.row(i).setZero();
          P.l[i] = rng.Chance(0.5) ? -kInf : -rng.Exponential() * (rng.Chance(0.5) ? 1.0 : 0.0);
          P.u[i] = rng.Chance(0.5) ? kInf : rng.Exponential();
          continue;
      }
    } else {
      c = rng.NormalVector(n) * std::pow(10.0, rng.Uniform(-1, 1));
    }
    P.C.row(i) = c.transpose();
    std::tie(P.l[i], P.u[i]) = RandomSides(c.dot(x0), c.norm(), o, rng);
  }
  return P;
}

// Unstructured random data: typically feasible for few equalities, often
// infeasible otherwise (the tests decide with an independent oracle).
inline QpProblem RandomGeneralQp(int n, int m, QpRng& rng) {
  QpProblem P;
  P.H = RandomSpd(n, rng, 2);
  P.g = 3.0 * rng.NormalVector(n);
  P.lb.resize(n);
  P.ub.resize(n);
  for (int j = 0; j < n; ++j) {
    const double a = rng.Normal(), b = rng.Normal();
    P.lb[j] = rng.Chance(0.5) ? -kInf : std::min(a, b) - 0.5;
    P.ub[j] = rng.Chance(0.5) ? kInf : std::max(a, b) + 0.5;
    if (rng.Chance(0.05)) P.lb[j] = P.ub[j] = rng.Normal();
  }
  P.C = rng.NormalMatrix(m, n);
  P.l.resize(m);
  P.u.resize(m);
  for (int i = 0; i < m; ++i) {
    const double a = 2 * rng.Normal(), b = 2 * rng.Normal();
    P.l[i] = rng.Chance(0.4) ? -kInf : std::min(a, b);
    P.u[i] = rng.Chance(0.4) ? kInf : std::max(a, b);
    if (rng.Chance(0.1)) P.l[i] = P.u[i] = a;
  }
  return P;
}

// Appends rows (C, l, u) at random positions (keeps the original order otherwise).
inline void InsertRows(QpProblem& P, const Eigen::MatrixXd& C, const Eigen::VectorXd& l, const Eigen::VectorXd& u,
                       QpRng& rng) {
  const int m0 = P.m(), k = static_cast<int>(l.size()), n = P.n();
  std::vector<int> pos(m0 + k, -1);  // -1 - j: new row j, else old row index
  for (int i = 0; i < m0; ++i) pos[i] = i;
  for (int j = 0; j < k; ++j) pos[m0 + j] = -1 - j;
  std::shuffle(pos.begin(), pos.end(), rng.engine());
  Eigen::MatrixXd C2(m0 + k, n);
  Eigen::VectorXd l2(m0 + k), u2(m0 + k);
  for (int i = 0; i < m0 + k; ++i) {
    if (pos[i] >= 0) {
      C2.row(i) = P.C.row(pos[i]);
      l2[i] = P.l[pos[i]];
      u2[i] = P.u[pos[i]];
    } else {
      C2.row(i) = C.row(-1 - pos[i]);
      l2[i] = l[-1 - pos[i]];
      u2[i] = u[-1 - pos[i]];
    }
  }
  P.C = C2;
  P.l = l2;
  P.u = u2;
}

// A provably infeasible problem built on a random feasible one by one of four
// constructions (kind 0..3), with margin delta > 0:
//   0: c^T x >= a + delta and c^T x <= a (two rows of C)
//   1: a finite box and a row with l = max over the box of c^T x + delta
//   2: conflicting equalities c^T x = a and (s c)^T x = s (a + delta)
//   3: a fixed variable lb_j = ub_j = v and a row s x_j >= s (v + delta), s > 0
inline QpProblem RandomInfeasibleQp(int n, int m, int kind, QpRng& rng, const FeasibleOptions& o = {}) {
  QpProblem P = RandomFeasibleQp(n, m, rng, o);
  const Eigen::VectorXd c = rng.NormalVector(n) * std::pow(10.0, rng.Uniform(-1, 1));
  const double delta = c.norm() * rng.Uniform(0.05, 1.0);
  const double a = 2 * rng.Normal() * c.norm();
  Eigen::MatrixXd Cn;
  Eigen::VectorXd ln, un;
  switch (kind) {
    case 0:
      Cn.resize(2, n);
      Cn.row(0) = c.transpose();
      Cn.row(1) = c.transpose();
      ln = Eigen::Vector2d(a + delta, -kInf);
      un = Eigen::Vector2d(kInf, a);
      break;
    case 1: {
      double hi = 0;
      for (int j = 0; j < n; ++j) {
        if (!std::isfinite(P.lb[j])) P.lb[j] = std::min(P.ub[j], 0.0) - rng.Exponential();
        if (!std::isfinite(P.ub[j])) P.ub[j] = std::max(P.lb[j], 0.0) + rng.Exponential();
        hi += std::max(c[j] * P.lb[j], c[j] * P.ub[j]);
      }
      Cn = c.transpose();
      ln = Eigen::VectorXd::Constant(1, hi + delta);
      un = Eigen::VectorXd::Constant(1, rng.Chance(0.5) ? kInf : hi + 2 * delta);
      break;
    }
    case 2: {
      const double s = (rng.Chance(0.5) ? -1 : 1) * rng.Uniform(0.3, 3);
      Cn.resize(2, n);
      Cn.row(0) = c.transpose();
      Cn.row(1) = s * c.transpose();
      ln = Eigen::Vector2d(a, s * (a + delta));
      un = ln;
      break;
    }
    default: {
      const int j = rng.Int(0, n - 1);
      const double v = rng.Normal(), s = rng.Uniform(0.3, 3), d = rng.Uniform(0.05, 1.0);
      P.lb[j] = P.ub[j] = v;
      Cn = Eigen::MatrixXd::Zero(1, n);
      Cn(0, j) = s;
      ln = Eigen::VectorXd::Constant(1, s * (v + d));
      un = Eigen::VectorXd::Constant(1, kInf);
      break;
    }
  }
  InsertRows(P, Cn, ln, un, rng);
  return P;
}

}  // namespace testing
}  // namespace tvcbf
