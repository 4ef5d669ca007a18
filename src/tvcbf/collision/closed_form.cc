// Closed-form alpha* for the pairs robot models are made of: sphere, capsule
// and box in every combination (ScalingSettings::closed_form).
//
// With r_A = 0 (the caller shifts positions) alpha* is the gauge of
// D = R_A A (-) R_B B at z = r_B - r_A. For these three shapes D is a rounded
// zonotope
//
//   D = Z (+) ball(r),   Z = { sum_k t_k g_k : |t_k| <= 1 },
//
// with one generator per capsule (its half axis) and three per box (its half
// edges), r the sum of the sphere and capsule radii (sphere/sphere: Z = {0};
// box/box: r = 0). The generators of B enter with either sign (Z is
// symmetric). alpha* = 1 / beta* where beta* z is the point where the ray
// from the origin (inside D) along z leaves D.
//
// Faces. For every pair (i, j) of non-parallel generators, nu = g_i x g_j /
// |g_i x g_j| (oriented with nu . z > 0) is the normal of two opposite flat
// faces of D, and h_D(nu) = sum_k |nu . g_k| + r its support value, so
//   alpha_f = nu . z / h_D(nu) <= alpha*      (every direction gives a lower bound).
// For r = 0 (box/box) the largest alpha_f is alpha* (a polytope's gauge is the
// maximum over its facet normals: the separating-axis test with 15 axes).
// For r > 0 it is alpha* exactly when the exit point lies on that face's
// flat part, which the decomposition below checks.
//
// Rounded edges and corners (r > 0, when the best face does not contain the
// exit). D is the union of the capsules of radius r around Z's edges
// { c + tau g_k } (c = sum_{l != k} sigma_l g_l, sigma in {-1, 1}^(m-1);
// interior segments are inside Z, so enumerating every sign pattern is safe)
// and of the face slabs, so beta* is the largest ray exit over these pieces:
// a quadratic per cylinder (with the segment parameter in range) and per
// corner ball. The feature is first guessed from the best face's coefficients
// (those out of range clamped: one left free gives an edge, none a corner)
// and only if that guess fails its certificate are all pieces enumerated
// (capsule/box, m = 4: 32 cylinders and 16 balls).
//
// Certificate. The result is accepted only if both bounds agree: the exit
// point is written as y = z / alpha = sum_k t_k g_k + r nu with |t_k| <= 1
// (a point of D, so alpha >= alpha*), and nu gives the lower bound
// nu . z / h_D(nu) <= alpha*. Otherwise (degenerate contacts where the
// decomposition is not found, rounding) the general ray cast runs instead.
//
// Outputs as the general solvers: p_W = alpha a with a = sum_{k of A} t_k g_k
// + r_A nu the point of R_A A on the contact (relative to r_A), n_W = alpha nu
// / (nu . z). Where the contact is a segment or a patch (parallel faces or
// edges) the witness, and with it the rotational gradient, is not unique:
// alpha* is not differentiable in the orientation there, and p_W is the
// minimum-norm decomposition of the contact (a valid subgradient).
//
// Fixed-size arrays only: no heap allocation, no exceptions, bounded loops.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "tvcbf/collision/scaling.h"

namespace tvcbf::internal {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr int kMaxGenerators = 6;
// Relative tolerance of the certificate (bounds agree, decomposition in range).
constexpr double kCertificateTol = 1e-10;

struct Zonotope {
  Vector3d g[kMaxGenerators];
  bool of_A[kMaxGenerators] = {};
  double norm2[kMaxGenerators] = {};
  int m = 0;
  double r = 0;    // total ball radius
  double r_A = 0;  // A's share of it
};

void Add(const Shape& S, double s, const Matrix3d& R, bool is_A, Zonotope& Z) {
  switch (S.type()) {
    case ShapeType::kSphere:
      Z.r += s * S.radius();
      if (is_A) Z.r_A += s * S.radius();
      return;
    case ShapeType::kCapsule:
      Z.g[Z.m] = (0.5 * s * S.length()) * R.col(0);
      Z.of_A[Z.m++] = is_A;
      Z.r += s * S.radius();
      if (is_A) Z.r_A += s * S.radius();
      return;
    case ShapeType::kBox:
      for (int i = 0; i < 3; ++i) {
        Z.g[Z.m] = (s * S.half_size()[i]) * R.col(i);
        Z.of_A[Z.m++] = is_A;
      }
      return;
    default:
      return;
  }
}

double Support(const Zonotope& Z, const Vector3d& nu) {
  double h = Z.r * nu.norm();
  for (int k = 0; k < Z.m; ++k) h += std::abs(nu.dot(Z.g[k]));
  return h;
}

// Largest root beta of a beta^2 - 2 b beta + c = 0 (a > 0), or -1 if none.
double LargestRoot(double a, double b, double c) {
  const double disc = b * b - a * c;
  if (!(disc >= 0)) return -1;
  const double sq = std::sqrt(disc);
  if (b >= 0) return (b + sq) / a;
  const double den = b - sq;  // < 0
  return den < 0 ? c / den : -1;
}

struct Exit {
  double beta = -1;
  double t[kMaxGenerators] = {};
  Vector3d x = Vector3d::Zero();  // the point of Z nearest to the exit
};

// Coefficients t of the point x of Z on a face or feature: generators with
// |nu . g_k| above the threshold are fixed at sign(nu . g_k); the others are
// the minimum-norm solution of sum_free t_k g_k = x - sum_fixed (t is left
// unclamped). Returns the reconstruction residual |sum t_k g_k - x|.
double Coefficients(const Zonotope& Z, const Vector3d& nu, const Vector3d& x, double* t) {
  int free_idx[kMaxGenerators];
  int nf = 0;
  Vector3d res = x;
  for (int k = 0; k < Z.m; ++k) {
    const double p = nu.dot(Z.g[k]);
    if (p * p > 1e-18 * Z.norm2[k]) {
      t[k] = p > 0 ? 1.0 : -1.0;
      res -= t[k] * Z.g[k];
    } else {
      free_idx[nf++] = k;
    }
  }
  if (nf == 1) {
    const int k = free_idx[0];
    t[k] = Z.g[k].dot(res) / Z.norm2[k];
  } else if (nf == 2) {
    const Vector3d& g1 = Z.g[free_idx[0]];
    const Vector3d& g2 = Z.g[free_idx[1]];
    const double a = Z.norm2[free_idx[0]], b = g1.dot(g2), c = Z.norm2[free_idx[1]];
    const double det = a * c - b * b;
    const double r1 = g1.dot(res), r2 = g2.dot(res);
    if (det > 1e-12 * a * c) {
      t[free_idx[0]] = (c * r1 - b * r2) / det;
      t[free_idx[1]] = (a * r2 - b * r1) / det;
    } else {  // parallel: minimum norm along their common line
      t[free_idx[0]] = r1 / (a + c);
      t[free_idx[1]] = r2 / (a + c);
    }
  } else if (nf > 2) {
    Matrix3d M = Matrix3d::Zero();
    double w = 0;
    for (int f = 0; f < nf; ++f) {
      M.noalias() += Z.g[free_idx[f]] * Z.g[free_idx[f]].transpose();
      w += Z.norm2[free_idx[f]];
    }
    M.noalias() += w * nu * nu.transpose();
    if (M.determinant() > 1e-12 * w * w * w) {
      const Vector3d y = M.inverse() * res;
      for (int f = 0; f < nf; ++f) t[free_idx[f]] = Z.g[free_idx[f]].dot(y);
    } else {
      for (int f = 0; f < nf; ++f) t[free_idx[f]] = Z.g[free_idx[f]].dot(res) / w;
    }
  }
  Vector3d recon = -x;
  for (int k = 0; k < Z.m; ++k) recon += t[k] * Z.g[k];
  return recon.norm();
}

// Coefficients in range (clamped to [-1, 1]) and a residual below the
// certificate tolerance.
bool Decompose(const Zonotope& Z, const Vector3d& nu, const Vector3d& x, double scale, double* t) {
  if (!(Coefficients(Z, nu, x, t) <= kCertificateTol * scale)) return false;
  for (int k = 0; k < Z.m; ++k) {
    if (!(std::abs(t[k]) <= 1 + kCertificateTol)) return false;
    t[k] = std::clamp(t[k], -1.0, 1.0);
  }
  return true;
}

// Ray exit of the capsule of radius r around the segment c + tau g (|tau| <=
// 1, u = g / |g|): updates e if larger. zp: z without its u component, a = |zp|^2.
void CylinderExit(const Zonotope& Z, const Vector3d& z, int k, const Vector3d& c, Exit& e) {
  const double gk = std::sqrt(Z.norm2[k]);
  const Vector3d u = Z.g[k] / gk;
  const Vector3d zp = z - z.dot(u) * u;
  const double a = zp.squaredNorm();
  if (!(a > 1e-24 * z.squaredNorm())) return;  // ray parallel to the edge: the corners cover it
  const Vector3d cp = c - c.dot(u) * u;
  const double beta = LargestRoot(a, zp.dot(cp), cp.squaredNorm() - Z.r * Z.r);
  if (!(beta > e.beta)) return;
  const double tau = (beta * z - c).dot(u) / gk;
  if (!(std::abs(tau) <= 1)) return;
  e.beta = beta;
  e.x = c + tau * Z.g[k];
}

void BallExit(const Zonotope& Z, const Vector3d& z, const Vector3d& c, Exit& e) {
  const double beta = LargestRoot(z.squaredNorm(), z.dot(c), c.squaredNorm() - Z.r * Z.r);
  if (!(beta > e.beta)) return;
  e.beta = beta;
  e.x = c;
}

// alpha, nu and t from the exit e (rounded edge or corner), certified.
bool FromExit(const Zonotope& Z, const Vector3d& z, double gsum, const Exit& e, double& alpha, Vector3d& nu,
              double* t) {
  if (!(e.beta > 0)) return false;
  const Vector3d y = e.beta * z;
  nu = y - e.x;
  const double nn = nu.norm();
  if (!(nn > 0)) return false;
  nu /= nn;
  alpha = 1 / e.beta;
  const double scale = y.norm() + gsum + Z.r;
  // The exit point is at distance r from Z and the decomposition in range.
  return std::abs(nn - Z.r) <= kCertificateTol * scale && Decompose(Z, nu, e.x, scale, t);
}

// The certificate: the lower bound from nu matches alpha.
bool Certified(const Zonotope& Z, const Vector3d& z, const Vector3d& nu, double alpha) {
  const double nz = nu.dot(z);
  if (!(nz > 0) || !std::isfinite(alpha)) return false;
  return std::abs(nz / Support(Z, nu) - alpha) <= kCertificateTol * alpha;
}

// ------------------------------------------------ specialised pairs
// The same construction written out for the pairs with at most two
// generators or without a ball (the general code above is their reference in
// closed_form_test via the ray cast; these only skip its loops).

// Writes the result from alpha, the unit normal nu and A's contact point a
// (relative to r_A).
bool Finish(double alpha, const Vector3d& nu, const Vector3d& a, const Vector3d& z, ScalingResult& result) {
  const double nz = nu.dot(z);
  if (!(nz > 0) || !std::isfinite(alpha) || !(alpha > 0)) return false;
  result.status = ScalingStatus::kSolved;
  result.alpha = alpha;
  result.p_W = alpha * a;
  result.n_W = (alpha / nz) * nu;
  result.iterations = 1;
  return true;
}

// Sphere / capsule: D is a capsule of radius r (both radii) around the
// segment [-L u, L u]. The exit is on the side (|tau| <= 1) or an end ball.
bool SphereCapsule(const Vector3d& z, double r, double r_A, const Vector3d& u, double L, bool capsule_is_A,
                   ScalingResult& result) {
  const double zu = z.dot(u);
  const Vector3d zp = z - zu * u;
  const double zp2 = zp.squaredNorm();
  double alpha, tau;
  Vector3d nu;
  const double zpn = std::sqrt(zp2);
  if (zpn > 0 && std::abs(zu) * r <= zpn * L) {
    // Side: the nearest point of the segment (scaled by alpha = |zp| / r) is interior.
    alpha = zpn / r;
    tau = zu / (alpha * L);
    nu = zp / zpn;
  } else {
    const double sgn = zu >= 0 ? 1.0 : -1.0;
    const double beta = LargestRoot(z.squaredNorm(), sgn * L * zu, L * L - r * r);
    if (!(beta > 0)) return false;
    alpha = 1 / beta;
    tau = sgn;
    nu = beta * z - (sgn * L) * u;
    const double nn = nu.norm();
    if (!(nn > 0)) return false;
    nu /= nn;
  }
  Vector3d a = r_A * nu;
  if (capsule_is_A) a += (tau * L) * u;
  return Finish(alpha, nu, a, z, result);
}

// Sphere / box: D is the box rounded by r. In the box frame (signs folded
// in, w >= 0) the distance from w to alpha Box is decreasing in alpha with
// breakpoints w_i / h_i, where coordinate i stops being clamped; the root of
// dist = alpha r lies between two breakpoints, where it solves a quadratic
// over the clamped coordinates (one: a face, two: an edge, three: a corner).
bool SphereBox(const Vector3d& z, double r, double r_A, const Matrix3d& R, const Vector3d& h, bool box_is_A,
               ScalingResult& result) {
  const Vector3d ws = R.transpose() * z;
  const Vector3d w = ws.cwiseAbs();
  const Vector3d b = w.cwiseQuotient(h);
  int o[3] = {0, 1, 2};
  if (b[o[0]] < b[o[1]]) std::swap(o[0], o[1]);
  if (b[o[1]] < b[o[2]]) std::swap(o[1], o[2]);
  if (b[o[0]] < b[o[1]]) std::swap(o[0], o[1]);
  // g(alpha) = dist - alpha r decreases from |w| > 0; the intervals in
  // increasing alpha are [0, b_o2] (three clamped), [b_o2, b_o1] (o0, o1),
  // [b_o1, inf) (o0 only; g < 0 beyond b_o0).
  int n_active;
  {
    const double a2 = b[o[2]];
    const double d0 = w[o[0]] - a2 * h[o[0]], d1 = w[o[1]] - a2 * h[o[1]];
    if (d0 * d0 + d1 * d1 <= (a2 * r) * (a2 * r)) {
      n_active = 3;  // g(b_o2) <= 0
    } else {
      const double a1 = b[o[1]];
      n_active = w[o[0]] - a1 * h[o[0]] <= a1 * r ? 2 : 1;
    }
  }
  double alpha;
  if (n_active == 1) {
    alpha = w[o[0]] / (h[o[0]] + r);
  } else {
    double qa = -r * r, qb = 0, qc = 0;
    for (int k = 0; k < n_active; ++k) {
      const int i = o[k];
      qa += h[i] * h[i];
      qb += w[i] * h[i];
      qc += w[i] * w[i];
    }
    const double den = qb + std::sqrt(std::max(qb * qb - qa * qc, 0.0));
    if (!(den > 0)) return false;
    alpha = qc / den;
  }
  // Nearest point of alpha Box to w and the outward normal.
  Vector3d c, v;
  for (int i = 0; i < 3; ++i) {
    c[i] = std::min(w[i], alpha * h[i]);
    v[i] = w[i] - c[i];
    if (ws[i] < 0) {
      c[i] = -c[i];
      v[i] = -v[i];
    }
  }
  const double vn = v.norm();
  if (!(vn > 0)) return false;
  const Vector3d nu = R * (v / vn);
  const Vector3d a = box_is_A ? Vector3d(R * (c / alpha)) : Vector3d(r_A * nu);
  return Finish(alpha, nu, a, z, result);
}

// Box / box (r = 0): the separating-axis form in A's frame. alpha* is the
// largest |L . z| / h_D(L) over the 15 axes (3 + 3 face normals, 9 edge
// cross products); the ratio does not depend on |L|, so the axes are not
// normalised. The witness comes from the general decomposition.
bool BoxBox(const Vector3d& z, const Matrix3d& R_A, const Vector3d& hA, const Matrix3d& R_B, const Vector3d& hB,
            ScalingResult& result) {
  const Matrix3d R = R_A.transpose() * R_B;  // B's axes in A's frame
  const Matrix3d Ra = R.cwiseAbs();
  const Vector3d zA = R_A.transpose() * z;
  double best = -1;
  Vector3d L_best = Vector3d::Zero();  // in A's frame
  for (int i = 0; i < 3; ++i) {
    const double den = hA[i] + Ra.row(i).dot(hB);
    const double ratio = std::abs(zA[i]) / den;
    if (ratio > best) {
      best = ratio;
      L_best = Vector3d::Unit(i);
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double den = Ra.col(j).dot(hA) + hB[j];
    const double ratio = std::abs(R.col(j).dot(zA)) / den;
    if (ratio > best) {
      best = ratio;
      L_best = R.col(j);
    }
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      // L = e_i x R_j, |L|^2 = 1 - R_ij^2.
      const double l2 = 1 - R(i, j) * R(i, j);
      if (!(l2 > 1e-12)) continue;  // parallel edges: covered by the face axes
      const double num = std::abs(zA[i2] * R(i1, j) - zA[i1] * R(i2, j));
      const double den = hA[i1] * Ra(i2, j) + hA[i2] * Ra(i1, j) + hB[j1] * Ra(i, j2) + hB[j2] * Ra(i, j1);
      const double ratio = num / den;
      if (ratio > best) {
        best = ratio;
        L_best = Vector3d::Unit(i).cross(R.col(j));
      }
    }
  }
  if (!(best > 0)) return false;
  Vector3d nu = R_A * L_best.normalized();
  if (nu.dot(z) < 0) nu = -nu;
  Zonotope Z;
  for (int i = 0; i < 3; ++i) {
    Z.g[i] = hA[i] * R_A.col(i);
    Z.of_A[i] = true;
    Z.g[3 + i] = hB[i] * R_B.col(i);
    Z.of_A[3 + i] = false;
  }
  Z.m = 6;
  double gsum = 0;
  for (int k = 0; k < 6; ++k) {
    Z.norm2[k] = Z.g[k].squaredNorm();
    gsum += std::sqrt(Z.norm2[k]);
  }
  const Vector3d x = z / best;
  double t[kMaxGenerators];
  if (!Decompose(Z, nu, x, x.norm() + gsum, t)) return false;
  const double alpha = nu.dot(z) / Support(Z, nu);  // = best, from the unit normal
  Vector3d a = Vector3d::Zero();
  for (int k = 0; k < 3; ++k) a += t[k] * Z.g[k];
  return Finish(alpha, nu, a, z, result);
}

// Capsule / capsule: D is the parallelogram spanned by the two half axes,
// rounded by both radii. The exit is on a flat face (both segment parameters
// in range), on a rounded edge or on a corner.
bool CapsuleCapsule(const Vector3d& z, const Vector3d& g1, const Vector3d& g2, double r, double r_A,
                    ScalingResult& result) {
  const double a = g1.squaredNorm(), b = g1.dot(g2), c = g2.squaredNorm();
  const Vector3d n = g1.cross(g2);
  const double n2 = n.squaredNorm();
  // Nearly parallel (sin of the angle below 1e-4): the face's normal and its
  // parameters (through the Gram matrix, condition ~ 1 / sin^2) lose too many
  // digits; the general code (with its certificate) takes these.
  if (!(n2 > 1e-8 * a * c)) return false;
  const double inv_nn = 1 / std::sqrt(n2);
  const double nz = n.dot(z) * inv_nn;
  const Vector3d nu_f = (nz >= 0 ? inv_nn : -inv_nn) * n;
  const double anz = std::abs(nz);
  if (!(anz > 0)) return false;
  const double inv_alpha = r / anz;
  const Vector3d x = inv_alpha * z - r * nu_f;
  const double r1 = g1.dot(x), r2 = g2.dot(x);
  const double inv_det = 1 / n2;  // det of the Gram matrix = |n|^2
  const double t1 = (c * r1 - b * r2) * inv_det, t2 = (a * r2 - b * r1) * inv_det;
  // The face only if its parameters reproduce the foot (a check on the
  // conditioning) and are in range.
  // (squared: |res| <= 1e-10 (|x| + |g1| + |g2|) is implied by this bound
  // up to a factor sqrt(3), without square roots)
  const bool face_ok = (t1 * g1 + t2 * g2 - x).squaredNorm() <= 3e-20 * (x.squaredNorm() + a + c);
  if (!face_ok) return false;
  if (std::abs(t1) <= 1 && std::abs(t2) <= 1) {
    const double alpha_f = anz / r;
    result.status = ScalingStatus::kSolved;
    result.alpha = alpha_f;
    result.p_W = alpha_f * (r_A * nu_f + t1 * g1);
    result.n_W = (1 / r) * nu_f;  // alpha nu / (nu . z) with nu . z = alpha r
    result.iterations = 1;
    return true;
  }
  // Not a face. First the feature the face's parameters point to (an edge
  // along the generator still in range, or the corner), accepted when the
  // nearest-point conditions hold there (the normal points out of the
  // parallelogram along every clamped generator); otherwise the largest exit
  // over the four rounded edges and the four corners.
  const double s1 = t1 >= 0 ? 1.0 : -1.0, s2 = t2 >= 0 ? 1.0 : -1.0;
  const double ga = std::sqrt(a), gc = std::sqrt(c);
  const Vector3d u[2] = {g1 / ga, g2 / gc};
  const Vector3d zp[2] = {z - z.dot(u[0]) * u[0], z - z.dot(u[1]) * u[1]};
  const double zp2[2] = {zp[0].squaredNorm(), zp[1].squaredNorm()};
  const double glen[2] = {ga, gc};
  const double z2 = z.squaredNorm(), rr = r * r;
  Exit e;
  // Edge along generator k through the point cc (the other generator's end).
  // e_t1: the exit point's coefficient of g1, recorded with the piece (not
  // recovered from e.x through the Gram matrix, which is ill-conditioned for
  // nearly parallel capsules). cc = a1 g1 + (a multiple of g2).
  double e_t1 = 0;
  const auto edge = [&](int k, const Vector3d& cc, double a1) {
    if (!(zp2[k] > 1e-24 * z2)) return;
    const Vector3d cp = cc - cc.dot(u[k]) * u[k];
    const double beta = LargestRoot(zp2[k], zp[k].dot(cp), cp.squaredNorm() - rr);
    if (!(beta > e.beta)) return;
    const double tau = (beta * z - cc).dot(u[k]) / glen[k];
    if (!(std::abs(tau) <= 1)) return;
    e.beta = beta;
    e.x = cc + tau * (k == 0 ? g1 : g2);
    e_t1 = k == 0 ? tau : a1;
  };
  const auto corner = [&](const Vector3d& cc, double a1) {
    const double beta = LargestRoot(z2, z.dot(cc), cc.squaredNorm() - rr);
    if (!(beta > e.beta)) return;
    e.beta = beta;
    e.x = cc;
    e_t1 = a1;
  };
  int free_k = -1;
  if (std::abs(t1) <= 1) {
    free_k = 0;
    edge(0, s2 * g2, 0);
  } else if (std::abs(t2) <= 1) {
    free_k = 1;
    edge(1, s1 * g1, s1);
  } else {
    corner(s1 * g1 + s2 * g2, s1);
  }
  Vector3d nu = Vector3d::Zero();
  bool accepted = false;
  if (e.beta > 0) {
    nu = e.beta * z - e.x;
    const double len = nu.norm();
    if (len > 0) {
      nu /= len;
      const double tol = 1e-12;
      accepted = (free_k == 0 || s1 * nu.dot(g1) >= -tol * ga) && (free_k == 1 || s2 * nu.dot(g2) >= -tol * gc);
    }
  }
  if (!accepted) {
    e = Exit{};
    for (const double sg : {-1.0, 1.0}) {
      edge(0, sg * g2, 0);
      edge(1, sg * g1, sg);
      corner(sg * (g1 + g2), sg);
      corner(sg * (g1 - g2), sg);
    }
    if (!(e.beta > 0)) return false;
    nu = e.beta * z - e.x;
    const double len = nu.norm();
    if (!(len > 0)) return false;
    nu /= len;
  }
  const double u1 = e_t1;
  return Finish(1 / e.beta, nu, r_A * nu + u1 * g1, z, result);
}

}  // namespace

bool SolveScalingClosedForm(const Shape& A, const Pose& X_WA, double scale_A, const Shape& B, const Pose& X_WB,
                            double scale_B, ScalingResult& result) {
  const auto supported = [](ShapeType t) {
    return t == ShapeType::kSphere || t == ShapeType::kCapsule || t == ShapeType::kBox;
  };
  if (!supported(A.type()) || !supported(B.type())) return false;
  const Vector3d z = X_WB.translation() - X_WA.translation();
  const double z2 = z.squaredNorm();
  if (!(z2 > 0) || !std::isfinite(z2)) return false;
  if (A.type() == ShapeType::kSphere && B.type() == ShapeType::kSphere) {
    // D is the ball of radius r_A + r_B: alpha = |z| / r, n = z / (r |z|),
    // p = r_A z / r (one square root, one division).
    const double rA = scale_A * A.radius(), rsum = rA + scale_B * B.radius();
    const double zn = std::sqrt(z2);
    const double inv = 1 / (rsum * zn);
    result.status = ScalingStatus::kSolved;
    result.alpha = z2 * inv;
    result.p_W = (rA * zn * inv) * z;
    result.n_W = inv * z;
    result.iterations = 1;
    return true;
  }
  // Specialised pairs.
  const ShapeType ta = A.type(), tb = B.type();
  if (ta == ShapeType::kSphere || tb == ShapeType::kSphere) {
    const bool sphere_is_A = ta == ShapeType::kSphere;
    const Shape& S = sphere_is_A ? A : B;
    const Shape& O = sphere_is_A ? B : A;
    const double sS = sphere_is_A ? scale_A : scale_B, sO = sphere_is_A ? scale_B : scale_A;
    const Matrix3d& R_O = sphere_is_A ? X_WB.rotation() : X_WA.rotation();
    if (O.type() == ShapeType::kCapsule) {
      const double rS = sS * S.radius(), rO = sO * O.radius();
      return SphereCapsule(z, rS + rO, sphere_is_A ? rS : rO, R_O.col(0), 0.5 * sO * O.length(), !sphere_is_A,
                           result);
    }
    if (O.type() == ShapeType::kBox) {
      const double rS = sS * S.radius();
      return SphereBox(z, rS, sphere_is_A ? rS : 0.0, R_O, sO * O.half_size(), !sphere_is_A, result);
    }
  }
  if (ta == ShapeType::kCapsule && tb == ShapeType::kCapsule &&
      CapsuleCapsule(z, (0.5 * scale_A * A.length()) * X_WA.rotation().col(0),
                     (0.5 * scale_B * B.length()) * X_WB.rotation().col(0),
                     scale_A * A.radius() + scale_B * B.radius(), scale_A * A.radius(), result)) {
    return true;
  }
  if (ta == ShapeType::kBox && tb == ShapeType::kBox &&
      BoxBox(z, X_WA.rotation(), scale_A * A.half_size(), X_WB.rotation(), scale_B * B.half_size(), result)) {
    return true;
  }
  Zonotope Z;
  Add(A, scale_A, X_WA.rotation(), true, Z);
  Add(B, scale_B, X_WB.rotation(), false, Z);
  double gsum = 0;
  for (int k = 0; k < Z.m; ++k) {
    Z.norm2[k] = Z.g[k].squaredNorm();
    gsum += std::sqrt(Z.norm2[k]);
  }

  double alpha = 0;
  Vector3d nu = Vector3d::Zero();
  double t[kMaxGenerators] = {};
  bool found = false;

  // Faces: the best lower bound.
  double best = -1;
  Vector3d best_nu = Vector3d::Zero();
  for (int i = 0; i < Z.m; ++i) {
    for (int j = i + 1; j < Z.m; ++j) {
      Vector3d c = Z.g[i].cross(Z.g[j]);
      const double nc2 = c.squaredNorm();
      if (!(nc2 > 1e-24 * Z.norm2[i] * Z.norm2[j])) continue;  // parallel
      c /= std::sqrt(nc2);
      double s = c.dot(z);
      if (s < 0) {
        c = -c;
        s = -s;
      }
      const double a = s / Support(Z, c);
      if (a > best) {
        best = a;
        best_nu = c;
      }
    }
  }
  if (best > 0) {
    const Vector3d x = z / best - Z.r * best_nu;  // foot of the exit point on Z
    const double scale = x.norm() + gsum + Z.r;
    const double residual = Coefficients(Z, best_nu, x, t);
    bool in_range = residual <= kCertificateTol * scale;
    for (int k = 0; k < Z.m && in_range; ++k) in_range = std::abs(t[k]) <= 1 + kCertificateTol;
    if (in_range) {
      for (int k = 0; k < Z.m; ++k) t[k] = std::clamp(t[k], -1.0, 1.0);
      alpha = best;
      nu = best_nu;
      found = true;
    } else if (Z.r > 0 && residual <= kCertificateTol * scale) {
      // Guess the rounded feature from the face's coefficients: those out of
      // range are clamped; one left free is an edge along it, none a corner.
      int free_k = -1, num_free = 0;
      Vector3d c = Vector3d::Zero();
      for (int k = 0; k < Z.m; ++k) {
        if (std::abs(t[k]) < 1) {
          free_k = k;
          ++num_free;
        }
      }
      Exit e;
      if (num_free == 1) {
        for (int k = 0; k < Z.m; ++k) {
          if (k != free_k) c += (t[k] > 0 ? 1.0 : -1.0) * Z.g[k];
        }
        CylinderExit(Z, z, free_k, c, e);
      } else if (num_free == 0) {
        for (int k = 0; k < Z.m; ++k) c += (t[k] > 0 ? 1.0 : -1.0) * Z.g[k];
        BallExit(Z, z, c, e);
      }
      found = FromExit(Z, z, gsum, e, alpha, nu, t) && Certified(Z, z, nu, alpha);
    }
  }
  if (!found && Z.r > 0) {
    // Every rounded edge and corner: the largest exit beta over the pieces.
    Exit e;
    const int others = Z.m - 1;
    for (int k = 0; k < Z.m; ++k) {
      for (int pattern = 0; pattern < (1 << others); ++pattern) {
        Vector3d c = Vector3d::Zero();
        for (int l = 0, bit = 0; l < Z.m; ++l) {
          if (l == k) continue;
          c += ((pattern >> bit++) & 1 ? 1.0 : -1.0) * Z.g[l];
        }
        CylinderExit(Z, z, k, c, e);
      }
    }
    for (int pattern = 0; pattern < (1 << Z.m); ++pattern) {
      Vector3d c = Vector3d::Zero();
      for (int l = 0; l < Z.m; ++l) c += ((pattern >> l) & 1 ? 1.0 : -1.0) * Z.g[l];
      BallExit(Z, z, c, e);
    }
    found = FromExit(Z, z, gsum, e, alpha, nu, t);
  }
  if (!found || !Certified(Z, z, nu, alpha)) return false;

  Vector3d a = Z.r_A * nu;
  for (int k = 0; k < Z.m; ++k) {
    if (Z.of_A[k]) a += t[k] * Z.g[k];
  }
  result.status = ScalingStatus::kSolved;
  result.alpha = alpha;
  result.p_W = alpha * a;
  result.n_W = (alpha / nu.dot(z)) * nu;
  result.iterations = 1;
  return true;
}

}  // namespace tvcbf::internal
