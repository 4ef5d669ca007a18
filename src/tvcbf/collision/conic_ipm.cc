// Reference solver: the minimum-scaling problem as a conic program
//
//   minimize  alpha   subject to  s = h - G x in K,  x = [p (3); alpha; extras],
//
// K = nonnegative orthant x (up to two) second-order cones, solved by a
// primal-dual interior-point method with Nesterov-Todd scaling and a Mehrotra
// predictor-corrector (the CVXOPT/ECOS family of methods). Everything is sized
// at compile time: no heap allocation.
//
// Each shape contributes rows that are homogeneous in (u, alpha, extras),
// u = R^T (p - r) the point in the shape's body frame (the shape scales about
// its origin). The problem is solved in units of a characteristic length (the
// larger bounding radius) and relative to r_A (done by the caller), which keeps
// it well scaled for far, large or tiny configurations.

#include <algorithm>
#include <cmath>

#include "tvcbf/collision/scaling.h"

namespace tvcbf::internal {
namespace {

constexpr int kMaxVars = 8;                          // p (3), alpha, extras (<= 2 per shape)
constexpr int kMaxLpRows = 2 * kMaxHalfspaces;       // polytope / polygon rows dominate
constexpr int kMaxRows = kMaxLpRows + 8;             // + two SOC blocks of dimension <= 4
constexpr int kAlpha = 3;

struct Problem {
  int n = 4;     // variables
  int m = 0;     // rows
  int n_lp = 0;  // orthant rows (first n_lp rows)
  int n_soc = 0;
  int soc_start[2] = {0, 0};
  int soc_dim[2] = {0, 0};
  int owner[kMaxRows];  // 0: rows of A, 1: rows of B
  double G[kMaxRows][kMaxVars];
  double h[kMaxRows];
};

// One body-frame row: s = f . u + g alpha + e0 x[e_index] + e1 x[e_index + 1].
struct BodyRow {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  double g = 0;
  double e0 = 0, e1 = 0;
};

// Appends rows of a shape at pose (R, r) (r already scaled), with length scale
// factor k = 1/ell. 'lp' selects the orthant rows or the SOC block.
class RowWriter {
 public:
  RowWriter(Problem& pr, const Eigen::Matrix3d& R, const Eigen::Vector3d& r, double scale, int owner,
            int extra_index)
      : pr_(pr), R_(R), r_(r), scale_(scale), owner_(owner), extra_(extra_index) {}

  void Add(const BodyRow& row) {
    const int i = pr_.m++;
    const Eigen::Vector3d fw = R_ * row.f;  // row.f . R^T (p - r) = fw . (p - r)
    for (int j = 0; j < kMaxVars; ++j) pr_.G[i][j] = 0;
    pr_.G[i][0] = -fw.x();
    pr_.G[i][1] = -fw.y();
    pr_.G[i][2] = -fw.z();
    // x in alpha (s S): only the alpha coefficient (the shape's size) scales.
    pr_.G[i][kAlpha] = -scale_ * row.g;
    if (row.e0 != 0) pr_.G[i][extra_] = -row.e0;
    if (row.e1 != 0) pr_.G[i][extra_ + 1] = -row.e1;
    pr_.h[i] = -fw.dot(r_);
    pr_.owner[i] = owner_;
  }

 private:
  Problem& pr_;
  const Eigen::Matrix3d& R_;
  const Eigen::Vector3d& r_;
  double scale_;
  int owner_;
  int extra_;
};

int NumExtras(const Shape& s) {
  switch (s.type()) {
    case ShapeType::kCapsule: return 1;
    case ShapeType::kPaddedPolygon: return 2;
    default: return 0;
  }
}

BodyRow Row(const Eigen::Vector3d& f, double g, double e0 = 0, double e1 = 0) {
  BodyRow r;
  r.f = f;
  r.g = g;
  r.e0 = e0;
  r.e1 = e1;
  return r;
}

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX(), kY = Eigen::Vector3d::UnitY(), kZ = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kO = Eigen::Vector3d::Zero();

void AddOrthantRows(const Shape& s, double k, RowWriter& w) {
  switch (s.type()) {
    case ShapeType::kBox:
    case ShapeType::kPolytope:
      for (int j = 0; j < s.num_halfspaces(); ++j) w.Add(Row(-s.normals()[j], k * s.offsets()[j]));
      break;
    case ShapeType::kCapsule: {
      const double hl = 0.5 * k * s.length();
      w.Add(Row(kO, hl, -1));
      w.Add(Row(kO, hl, +1));
      break;
    }
    case ShapeType::kCylinder: {
      const double hl = 0.5 * k * s.length();
      w.Add(Row(-kX, hl));
      w.Add(Row(kX, hl));
      break;
    }
    case ShapeType::kCone: w.Add(Row(-kX, 0.25 * k * s.height())); break;
    case ShapeType::kPaddedPolygon:
      for (int j = 0; j < s.num_halfspaces(); ++j) {
        const Eigen::Vector3d& c = s.normals()[j];
        w.Add(Row(kO, k * s.offsets()[j], -c.x(), -c.y()));
      }
      break;
    default: break;
  }
}

// Returns the SOC dimension added (0 if none).
int AddSocRows(const Shape& s, double k, RowWriter& w) {
  switch (s.type()) {
    case ShapeType::kSphere:
      w.Add(Row(kO, k * s.radius()));
      w.Add(Row(kX, 0));
      w.Add(Row(kY, 0));
      w.Add(Row(kZ, 0));
      return 4;
    case ShapeType::kEllipsoid: {
      // |U u| <= alpha, written for the scaled ellipsoid (U / k).
      const Eigen::Matrix3d Us = s.U() / k;
      w.Add(Row(kO, 1.0));
      for (int i = 0; i < 3; ++i) w.Add(Row(Us.row(i).transpose(), 0));
      return 4;
    }
    case ShapeType::kCapsule:
      w.Add(Row(kO, k * s.radius()));
      w.Add(Row(kX, 0, -1));
      w.Add(Row(kY, 0));
      w.Add(Row(kZ, 0));
      return 4;
    case ShapeType::kCylinder:
      w.Add(Row(kO, k * s.radius()));
      w.Add(Row(kY, 0));
      w.Add(Row(kZ, 0));
      return 3;
    case ShapeType::kCone: {
      const double t = s.tan_half_angle();
      w.Add(Row(t * kX, t * 0.75 * k * s.height()));
      w.Add(Row(kY, 0));
      w.Add(Row(kZ, 0));
      return 3;
    }
    case ShapeType::kPaddedPolygon:
      w.Add(Row(kO, k * s.radius()));
      w.Add(Row(kX, 0, -1, 0));
      w.Add(Row(kY, 0, 0, -1));
      w.Add(Row(kZ, 0));
      return 4;
    default: return 0;
  }
}

void BuildProblem(const Shape& A, const Eigen::Matrix3d& RA, const Eigen::Vector3d& rA, double sA, const Shape& B,
                  const Eigen::Matrix3d& RB, const Eigen::Vector3d& rB, double sB, double k, Problem& pr) {
  const int ea = NumExtras(A);
  pr.n = 4 + ea + NumExtras(B);
  pr.m = 0;
  RowWriter wa(pr, RA, rA, sA, 0, 4);
  RowWriter wb(pr, RB, rB, sB, 1, 4 + ea);
  AddOrthantRows(A, k, wa);
  AddOrthantRows(B, k, wb);
  pr.n_lp = pr.m;
  pr.n_soc = 0;
  for (int side = 0; side < 2; ++side) {
    const int start = pr.m;
    const int dim = side == 0 ? AddSocRows(A, k, wa) : AddSocRows(B, k, wb);
    if (dim > 0) {
      pr.soc_start[pr.n_soc] = start;
      pr.soc_dim[pr.n_soc] = dim;
      ++pr.n_soc;
    }
  }
}

// ---------------------------------------------------------------- cone algebra

struct Vec {
  double v[kMaxRows];
};
struct XVec {
  double v[kMaxVars];
};

// NT scaling. LP: W = diag(w). SOC block b: W = eta (2 wb wb^T - J).
struct Scaling {
  double w[kMaxLpRows];
  double eta[2];
  double wb[2][4];
};

inline double Dot(const double* a, const double* b, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

// J-norm squared of a SOC vector, computed as (x0 - |x1|)(x0 + |x1|).
inline double SocDet(const double* x, int d) {
  const double r = std::sqrt(Dot(x + 1, x + 1, d - 1));
  return (x[0] - r) * (x[0] + r);
}

bool ComputeScaling(const Problem& pr, const Vec& s, const Vec& z, Scaling& W, Vec& lambda) {
  for (int i = 0; i < pr.n_lp; ++i) {
    if (!(s.v[i] > 0) || !(z.v[i] > 0)) return false;
    W.w[i] = std::sqrt(s.v[i] / z.v[i]);
    lambda.v[i] = std::sqrt(s.v[i] * z.v[i]);
  }
  for (int b = 0; b < pr.n_soc; ++b) {
    const int o = pr.soc_start[b], d = pr.soc_dim[b];
    const double ss = SocDet(s.v + o, d), zz = SocDet(z.v + o, d);
    if (!(ss > 0) || !(zz > 0) || !(s.v[o] > 0) || !(z.v[o] > 0)) return false;
    const double sn = std::sqrt(ss), zn = std::sqrt(zz);
    double sb[4] = {0, 0, 0, 0}, zb[4] = {0, 0, 0, 0};
    for (int i = 0; i < d; ++i) {
      sb[i] = s.v[o + i] / sn;
      zb[i] = z.v[o + i] / zn;
    }
    const double gamma = std::sqrt(0.5 * (1.0 + Dot(sb, zb, d)));
    // v = (s_bar + J z_bar) / (2 gamma) is the J-normalised point with
    // P(v) z_bar = s_bar (P the quadratic representation); W needs its
    // J-normalised square root (v + e) / sqrt(2 (1 + v0)).
    double v[4];
    v[0] = (sb[0] + zb[0]) / (2 * gamma);
    for (int i = 1; i < d; ++i) v[i] = (sb[i] - zb[i]) / (2 * gamma);
    const double root = std::sqrt(2 * (1 + v[0]));
    double* wb = W.wb[b];
    wb[0] = (v[0] + 1) / root;
    for (int i = 1; i < d; ++i) wb[i] = v[i] / root;
    W.eta[b] = std::sqrt(sn / zn);
    // lambda = W z
    const double wz = Dot(wb, z.v + o, d);
    lambda.v[o] = W.eta[b] * (2 * wb[0] * wz - z.v[o]);
    for (int i = 1; i < d; ++i) lambda.v[o + i] = W.eta[b] * (2 * wb[i] * wz + z.v[o + i]);
  }
  return true;
}

// y = W x (inverse = false) or W^{-1} x (inverse = true), for a full row vector.
void ApplyW(const Problem& pr, const Scaling& W, bool inverse, const double* x, double* y) {
  for (int i = 0; i < pr.n_lp; ++i) y[i] = inverse ? x[i] / W.w[i] : x[i] * W.w[i];
  for (int b = 0; b < pr.n_soc; ++b) {
    const int o = pr.soc_start[b], d = pr.soc_dim[b];
    const double* wb = W.wb[b];
    if (!inverse) {
      const double t = Dot(wb, x + o, d);
      y[o] = W.eta[b] * (2 * wb[0] * t - x[o]);
      for (int i = 1; i < d; ++i) y[o + i] = W.eta[b] * (2 * wb[i] * t + x[o + i]);
    } else {
      // W^{-1} = (1/eta) (2 (J wb)(J wb)^T - J)
      double t = wb[0] * x[o];
      for (int i = 1; i < d; ++i) t -= wb[i] * x[o + i];
      y[o] = (2 * wb[0] * t - x[o]) / W.eta[b];
      for (int i = 1; i < d; ++i) y[o + i] = (-2 * wb[i] * t + x[o + i]) / W.eta[b];
    }
  }
}

// Jordan product u o v.
void JordanProduct(const Problem& pr, const double* u, const double* v, double* out) {
  for (int i = 0; i < pr.n_lp; ++i) out[i] = u[i] * v[i];
  for (int b = 0; b < pr.n_soc; ++b) {
    const int o = pr.soc_start[b], d = pr.soc_dim[b];
    out[o] = Dot(u + o, v + o, d);
    for (int i = 1; i < d; ++i) out[o + i] = u[o] * v[o + i] + v[o] * u[o + i];
  }
}

// Solves lambda o x = d for x.
void JordanDivide(const Problem& pr, const double* lam, const double* d, double* x) {
  for (int i = 0; i < pr.n_lp; ++i) x[i] = d[i] / lam[i];
  for (int b = 0; b < pr.n_soc; ++b) {
    const int o = pr.soc_start[b], dim = pr.soc_dim[b];
    const double l0 = lam[o];
    const double det = SocDet(lam + o, dim);
    const double l1d1 = Dot(lam + o + 1, d + o + 1, dim - 1);
    const double x0 = (l0 * d[o] - l1d1) / det;
    x[o] = x0;
    for (int i = 1; i < dim; ++i) x[o + i] = (d[o + i] - x0 * lam[o + i]) / l0;
  }
}

// Largest t in [0, tmax] with u + t du in K (u strictly inside).
double MaxStep(const Problem& pr, const double* u, const double* du, double tmax) {
  double t = tmax;
  for (int i = 0; i < pr.n_lp; ++i) {
    if (du[i] < 0) t = std::min(t, -u[i] / du[i]);
  }
  for (int b = 0; b < pr.n_soc; ++b) {
    const int o = pr.soc_start[b], d = pr.soc_dim[b];
    // q(t) = a t^2 + bq t + c, c > 0: first positive root.
    const double a = SocDet(du + o, d);
    const double bq = 2 * (u[o] * du[o] - Dot(u + o + 1, du + o + 1, d - 1));
    const double c = SocDet(u + o, d);
    double root = tmax;
    if (std::abs(a) < 1e-300) {
      if (bq < 0) root = -c / bq;
    } else {
      const double disc = bq * bq - 4 * a * c;
      if (disc >= 0) {
        const double sq = std::sqrt(disc);
        const double q = -0.5 * (bq + (bq >= 0 ? sq : -sq));
        const double r1 = q / a, r2 = q != 0 ? c / q : tmax;
        if (r1 > 0) root = std::min(root, r1);
        if (r2 > 0) root = std::min(root, r2);
      }
    }
    // Also the apex half-space u0 + t du0 >= 0.
    if (du[o] < 0) root = std::min(root, -u[o] / du[o]);
    t = std::min(t, root);
  }
  return std::max(t, 0.0);
}

// Distance to leave K along e: returns the least a with u + a e in K shifted
// (CVXOPT's initial point rule): max over cones of (-u_i) or (|u1| - u0).
double ConeViolation(const Problem& pr, const double* u) {
  double a = -1e300;
  for (int i = 0; i < pr.n_lp; ++i) a = std::max(a, -u[i]);
  for (int b = 0; b < pr.n_soc; ++b) {
    const int o = pr.soc_start[b], d = pr.soc_dim[b];
    a = std::max(a, std::sqrt(Dot(u + o + 1, u + o + 1, d - 1)) - u[o]);
  }
  return a;
}

void AddIdentity(const Problem& pr, double a, double* u) {
  for (int i = 0; i < pr.n_lp; ++i) u[i] += a;
  for (int b = 0; b < pr.n_soc; ++b) u[pr.soc_start[b]] += a;
}

// ---------------------------------------------------------------- linear algebra

struct Chol {
  double L[kMaxVars][kMaxVars];
};

template <int N>
inline double DotN(const double* a, const double* b) {
  double s = 0;
  for (int i = 0; i < N; ++i) s += a[i] * b[i];
  return s;
}

// Cholesky of H + delta I, increasing delta on failure. Returns false if the
// matrix cannot be made definite.
template <int N>
bool Factor(const double (&H)[kMaxVars][kMaxVars], Chol& c) {
  constexpr int n = N;
  double maxdiag = 0;
  for (int i = 0; i < n; ++i) maxdiag = std::max(maxdiag, H[i][i]);
  if (!(maxdiag > 0) || !std::isfinite(maxdiag)) return false;
  double delta = 1e-14 * maxdiag;
  for (int attempt = 0; attempt < 6; ++attempt, delta *= 100) {
    bool ok = true;
    for (int j = 0; j < n && ok; ++j) {
      double d = H[j][j] + delta;
      for (int k = 0; k < j; ++k) d -= c.L[j][k] * c.L[j][k];
      if (!(d > 1e-300)) {
        ok = false;
        break;
      }
      const double ljj = std::sqrt(d);
      c.L[j][j] = ljj;
      for (int i = j + 1; i < n; ++i) {
        double v = H[i][j];
        for (int k = 0; k < j; ++k) v -= c.L[i][k] * c.L[j][k];
        c.L[i][j] = v / ljj;
      }
    }
    if (ok) return true;
  }
  return false;
}

template <int N>
void Solve(const Chol& c, double* x) {
  constexpr int n = N;
  for (int i = 0; i < n; ++i) {
    double v = x[i];
    for (int k = 0; k < i; ++k) v -= c.L[i][k] * x[k];
    x[i] = v / c.L[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double v = x[i];
    for (int k = i + 1; k < n; ++k) v -= c.L[k][i] * x[k];
    x[i] = v / c.L[i][i];
  }
}

// y = G x
template <int N>
void MulG(const Problem& pr, const double* x, double* y) {
  for (int i = 0; i < pr.m; ++i) y[i] = DotN<N>(pr.G[i], x);
}
// y = G^T v
template <int N>
void MulGt(const Problem& pr, const double* v, double* y) {
  for (int j = 0; j < N; ++j) y[j] = 0;
  for (int i = 0; i < pr.m; ++i) {
    const double vi = v[i];
    for (int j = 0; j < N; ++j) y[j] += pr.G[i][j] * vi;
  }
}

// ---------------------------------------------------------------- the method

template <int N>
class Ipm {
 public:
  explicit Ipm(const Problem& pr) : pr_(pr) {}

  // Returns status; x, s, z hold the final iterate.
  ScalingStatus Run(const ScalingSettings& settings, int& iterations) {
    iterations = 0;
    if (!Initialise()) return ScalingStatus::kNumericalError;
    const int deg = pr_.n_lp + pr_.n_soc;
    double hnorm = 0;
    for (int i = 0; i < pr_.m; ++i) hnorm = std::max(hnorm, std::abs(pr_.h[i]));
    const double tol = std::max(settings.tolerance, 1e-15);
    // Primal infeasibility moves alpha to first order, so it is held to tol.
    // The dual residual r_x only enters alpha at second order
    // (alpha - alpha* <= r_x^T (x - x*) + s^T z) and the normal linearly, so a
    // looser bound suffices; it also stalls first in floating point.
    const double pfeas_tol = tol;
    const double dfeas_tol = std::max(std::sqrt(tol), tol);

    for (int it = 0; it <= settings.max_iterations; ++it) {
      // Residuals: r_x = G^T z + c, r_z = G x + s - h.
      MulGt<N>(pr_, z_.v, rx_.v);
      rx_.v[kAlpha] += 1.0;
      MulG<N>(pr_, x_.v, rz_.v);
      for (int i = 0; i < pr_.m; ++i) rz_.v[i] += s_.v[i] - pr_.h[i];
      const double gap = Dot(s_.v, z_.v, pr_.m);
      double pres = 0, dres = 0;
      for (int i = 0; i < pr_.m; ++i) pres = std::max(pres, std::abs(rz_.v[i]));
      for (int j = 0; j < N; ++j) dres = std::max(dres, std::abs(rx_.v[j]));
      pres /= (1 + hnorm);
      const double alpha = x_.v[kAlpha];
      if (!std::isfinite(gap) || !std::isfinite(pres) || !std::isfinite(dres) || !std::isfinite(alpha)) {
        return ScalingStatus::kNumericalError;
      }
      // alpha > 0: the origins are distinct here (ComputeScaling handles
      // coincident ones), so alpha* > 0; a non-positive iterate (possible
      // within the absolute gap floor when alpha* << 1e-3) is not an answer.
      if (pres <= pfeas_tol && dres <= dfeas_tol && gap <= tol * std::max(std::abs(alpha), 1e-3) && alpha > 0) {
        return ScalingStatus::kSolved;
      }
      if (it == settings.max_iterations) break;
      iterations = it + 1;
      const double mu = gap / deg;

      if (!ComputeScaling(pr_, s_, z_, W_, lambda_)) return ScalingStatus::kNumericalError;
      // Gt = W^{-1} G (column by column), H = Gt^T Gt.
      for (int j = 0; j < N; ++j) {
        for (int i = 0; i < pr_.m; ++i) col_.v[i] = pr_.G[i][j];
        ApplyW(pr_, W_, true, col_.v, tmp_.v);
        for (int i = 0; i < pr_.m; ++i) Gt_[i][j] = tmp_.v[i];
      }
      for (int a = 0; a < N; ++a) {
        for (int b = 0; b <= a; ++b) {
          double v = 0;
          for (int i = 0; i < pr_.m; ++i) v += Gt_[i][a] * Gt_[i][b];
          H_[a][b] = H_[b][a] = v;
        }
      }
      if (!Factor<N>(H_, chol_)) return ScalingStatus::kNumericalError;
      ApplyW(pr_, W_, true, rz_.v, Winv_rz_.v);

      // Predictor: d = -lambda o lambda.
      JordanProduct(pr_, lambda_.v, lambda_.v, d_.v);
      for (int i = 0; i < pr_.m; ++i) d_.v[i] = -d_.v[i];
      Direction(d_, 0, dx_, ds_, dz_);
      const double step_aff = std::min(MaxStep(pr_, s_.v, ds_.v, 1.0), MaxStep(pr_, z_.v, dz_.v, 1.0));
      const double sigma = std::pow(1.0 - step_aff, 3);

      // Corrector: d = -lambda o lambda - (W^{-1} ds_a) o (W dz_a) + sigma mu e.
      ApplyW(pr_, W_, true, ds_.v, tmp_.v);
      ApplyW(pr_, W_, false, dz_.v, col_.v);
      JordanProduct(pr_, tmp_.v, col_.v, d2_.v);
      for (int i = 0; i < pr_.m; ++i) d_.v[i] -= d2_.v[i];
      AddIdentity(pr_, sigma * mu, d_.v);
      Direction(d_, 1, dx_, ds_, dz_);
      double step = std::min(MaxStep(pr_, s_.v, ds_.v, 1e300), MaxStep(pr_, z_.v, dz_.v, 1e300));
      step = std::min(1.0, 0.99 * step);
      if (!(step > 0)) return ScalingStatus::kNumericalError;
      for (int j = 0; j < N; ++j) x_.v[j] += step * dx_.v[j];
      for (int i = 0; i < pr_.m; ++i) {
        s_.v[i] += step * ds_.v[i];
        z_.v[i] += step * dz_.v[i];
      }
    }
    return ScalingStatus::kMaxIterations;
  }

  const XVec& x() const { return x_; }
  const Vec& z() const { return z_; }

 private:
  // CVXOPT-style start: x = argmin |G x - h|, s = h - G x, z = argmin |z|
  // s.t. G^T z + c = 0, both shifted into the cone interior.
  bool Initialise() {
    for (int a = 0; a < N; ++a) {
      for (int b = 0; b <= a; ++b) {
        double v = 0;
        for (int i = 0; i < pr_.m; ++i) v += pr_.G[i][a] * pr_.G[i][b];
        H_[a][b] = H_[b][a] = v;
      }
    }
    if (!Factor<N>(H_, chol_)) return false;
    MulGt<N>(pr_, pr_.h, x_.v);
    Solve<N>(chol_, x_.v);
    MulG<N>(pr_, x_.v, s_.v);
    for (int i = 0; i < pr_.m; ++i) s_.v[i] = pr_.h[i] - s_.v[i];
    XVec c{};
    for (int j = 0; j < N; ++j) c.v[j] = 0;
    c.v[kAlpha] = 1.0;
    Solve<N>(chol_, c.v);
    MulG<N>(pr_, c.v, z_.v);
    for (int i = 0; i < pr_.m; ++i) z_.v[i] = -z_.v[i];
    const double as = ConeViolation(pr_, s_.v), az = ConeViolation(pr_, z_.v);
    if (as >= -1e-8) AddIdentity(pr_, 1 + std::max(as, 0.0), s_.v);
    if (az >= -1e-8) AddIdentity(pr_, 1 + std::max(az, 0.0), z_.v);
    return true;
  }

  // Newton direction for complementarity right-hand side d, using the current
  // factorisation, W and W^{-1} r_z.
  void Direction(const Vec& d, int refinements, XVec& dx, Vec& ds, Vec& dz) {
    JordanDivide(pr_, lambda_.v, d.v, dst_.v);
    // q = W^{-1} r_z + ds~ ; rhs = -r_x - Gt^T q
    for (int i = 0; i < pr_.m; ++i) q_.v[i] = Winv_rz_.v[i] + dst_.v[i];
    for (int j = 0; j < N; ++j) {
      double v = -rx_.v[j];
      for (int i = 0; i < pr_.m; ++i) v -= Gt_[i][j] * q_.v[i];
      dx.v[j] = v;
    }
    Solve<N>(chol_, dx.v);
    // dz = W^{-1} (Gt dx + q); ds = -r_z - G dx
    for (int i = 0; i < pr_.m; ++i) tmp_.v[i] = DotN<N>(Gt_[i], dx.v) + q_.v[i];
    ApplyW(pr_, W_, true, tmp_.v, dz.v);
    // Iterative refinement of the dual equation G^T dz = -r_x, which the
    // normal equations (ill-conditioned near the optimum, regularised) only
    // satisfy approximately: solve H e = -r_x - G^T dz and correct.
    for (int pass = 0; pass < refinements; ++pass) {
      MulGt<N>(pr_, dz.v, ex_.v);
      double emax = 0, rmax = 0;
      for (int j = 0; j < N; ++j) {
        ex_.v[j] = -rx_.v[j] - ex_.v[j];
        emax = std::max(emax, std::abs(ex_.v[j]));
        rmax = std::max(rmax, std::abs(rx_.v[j]));
      }
      if (emax <= 1e-15 * (1 + rmax)) break;
      Solve<N>(chol_, ex_.v);
      for (int j = 0; j < N; ++j) dx.v[j] += ex_.v[j];
      for (int i = 0; i < pr_.m; ++i) tmp_.v[i] = DotN<N>(Gt_[i], ex_.v);
      ApplyW(pr_, W_, true, tmp_.v, col_.v);
      for (int i = 0; i < pr_.m; ++i) dz.v[i] += col_.v[i];
    }
    MulG<N>(pr_, dx.v, ds.v);
    for (int i = 0; i < pr_.m; ++i) ds.v[i] = -rz_.v[i] - ds.v[i];
  }

  const Problem& pr_;
  XVec x_, dx_, rx_, ex_;
  Vec s_, z_, ds_, dz_, rz_, lambda_, d_, d2_, dst_, q_, tmp_, col_, Winv_rz_;
  Scaling W_;
  double Gt_[kMaxRows][kMaxVars];
  double H_[kMaxVars][kMaxVars];
  Chol chol_;
};

template <class Solver>
void Finish(Solver&& ipm, const Problem& pr, const ScalingSettings& settings, double ell, double k,
            ScalingResult& result) {
  int iterations = 0;
  result.status = ipm.Run(settings, iterations);
  result.iterations = iterations;
  const XVec& x = ipm.x();
  const Vec& z = ipm.z();
  result.alpha = x.v[kAlpha];
  result.p_W = ell * Eigen::Vector3d(x.v[0], x.v[1], x.v[2]);
  // d alpha / d r_B = -G_{B,p}^T z_B; stationarity gives the same from A with
  // the opposite sign. Average both (they agree to the dual residual).
  Eigen::Vector3d nA = Eigen::Vector3d::Zero(), nB = Eigen::Vector3d::Zero();
  for (int i = 0; i < pr.m; ++i) {
    const Eigen::Vector3d gi(pr.G[i][0], pr.G[i][1], pr.G[i][2]);
    (pr.owner[i] == 0 ? nA : nB) += z.v[i] * gi;
  }
  result.n_W = 0.5 * (nA - nB) * k;
}

}  // namespace

void SolveScalingInteriorPoint(const Shape& A, const Pose& X_WA, double sA, const Shape& B, const Pose& X_WB,
                               double sB, const ScalingSettings& settings, ScalingResult& result) {
  const double ell = std::max(sA * A.bounding_radius(), sB * B.bounding_radius());
  const double k = 1.0 / ell;
  Problem pr;
  BuildProblem(A, X_WA.rotation(), k * X_WA.translation(), sA, B, X_WB.rotation(), k * X_WB.translation(), sB, k, pr);
  switch (pr.n) {
    case 4: Finish(Ipm<4>(pr), pr, settings, ell, k, result); break;
    case 5: Finish(Ipm<5>(pr), pr, settings, ell, k, result); break;
    case 6: Finish(Ipm<6>(pr), pr, settings, ell, k, result); break;
    case 7: Finish(Ipm<7>(pr), pr, settings, ell, k, result); break;
    default: Finish(Ipm<8>(pr), pr, settings, ell, k, result); break;
  }
}

}  // namespace tvcbf::internal
