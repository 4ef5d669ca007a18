// Support-mapped ray cast for the minimum scaling factor (ScalingMethod::kSupportRaycast).
//
// With r_A = 0 (the caller shifts positions), alpha* is the gauge of
// D = R_A A - R_B B at z = r_B: alpha* = |z| / beta*, where beta* d (d = z/|z|)
// is the point where the ray from the origin (interior of D) along d leaves D.
// In terms of the support function h of D (h(m) = h_A(R_A^T m) + h_B(-R_B^T m)),
//
//   beta* = min { h(m) : m . d = 1 },                                        (*)
//
// a convex problem on a 2-D affine plane (m = d + E u). Two methods are used.
//
// Active-piece Newton (pairs with a curved shape). Every support point comes
// from a "piece" of D: a fixed feature point of each shape (capsule end,
// polytope vertex, cylinder cap centre, cone apex, ...) plus a smooth part
// (ball, disk, ellipsoid) whose support map and its derivative (the Hessian J of
// the support function) are known in closed form. Locally h is the maximum of
// the smooth convex support functions h_k of a few pieces, so (*) is a small
// minimax problem, solved by SQP: at each iterate the QP
//   min t + du^T H du / 2  s.t.  h_k + g_k . du <= t,  H = sum lambda_k H_k,
// over a bundle of pieces (active set; at most three active in 2-D) gives the
// step. This converges quadratically at smooth optima (one piece), along kinks
// (two pieces: capsule / cylinder sides, rounded polytope edges) and at flat
// faces with curved rims (three pieces). The step is safeguarded by a line
// search on the true support function, whose support points also extend the
// bundle. Two special cases: the flat disk faces of cylinders and cones (the
// disk's support function has a conical kink at the face normal) are tested
// directly (DiskFaceCheck), and Newton steps may not jump across a disk axis.
// Convergence: the combination x = sum lambda_k s_k of the pieces' support
// points lies on the ray and matches h(m) (see NewtonStage).
//
// Minkowski portal refinement (MPR, XenoCollide style), for polytope pairs and
// as the fallback when the Newton stage fails. A portal (triangle of support
// points whose cone from the origin contains d) gives a certified lower bound
// (its crossing with the ray) and every support query an upper bound; for
// polyhedral D it terminates exactly. While curved pairs are refined by MPR,
// Newton is retried from the current portal.
//
// Outputs: alpha = |z| / beta; the witness p = alpha sum lambda_i a_i from the
// support points a_i in R_A A of the final combination (p is in both scaled
// shapes up to the residual); n_W = alpha m / (m . z) for the final normal m.
//
// Fixed-size Eigen only: no heap allocation, no exceptions, bounded loops.
// Define TVCBF_MPR_TRACE to print the iterations to stderr.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "tvcbf/collision/scaling.h"

#ifdef TVCBF_MPR_TRACE
#include <cstdio>
#define MPR_TRACE(...) std::fprintf(stderr, __VA_ARGS__)
#else
#define MPR_TRACE(...) ((void)0)
#endif

namespace tvcbf::internal {
namespace {

using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Matrix32d = Eigen::Matrix<double, 3, 2>;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr int kInternalIterationCap = 500;
constexpr int kMaxDiscoveryIterations = 64;
constexpr int kMaxNewtonAttempts = 4;
constexpr int kMaxNewtonIterations = 24;
constexpr int kMaxLineSearch = 6;
constexpr double kMaxStep = 1.0;
// Curved pairs start with the Newton stage from the ray direction; MPR is the
// fallback (and the only method for polytope pairs).
constexpr bool kNewtonFirst = true;

// ---------------------------------------------------------------- pieces

enum class Smooth : std::uint8_t { kNone, kBall, kDisk, kEllipsoid };

// One shape's contribution to a support point: a fixed body-frame point plus a
// smooth part. feature identifies the fixed point within the shape.
struct Part {
  Vector3d c = Vector3d::Zero();
  int feature = 0;
  Smooth smooth = Smooth::kNone;
};

bool SamePart(const Part& x, const Part& y) { return x.feature == y.feature && x.smooth == y.smooth; }

double Sign(double v) { return v >= 0 ? 1.0 : -1.0; }

class ShapeCtx {
 public:
  // scale > 0 multiplies the shape about its origin: every size scales, the
  // support point and the support function's Hessian scale with it.
  void Init(const Shape& shape, double scale, const Matrix3d& R, const Matrix32d& E) {
    shape_ = &shape;
    scale_ = scale;
    type_ = shape.type();
    R_ = R;
    F_ = R.transpose() * E;
    r_ = scale * shape.radius();
    half_length_ = 0.5 * scale * shape.length();
    height_ = scale * shape.height();
    if (type_ == ShapeType::kEllipsoid) {
      P_inv_ = (scale * scale) * shape.P_inv();
      FPF_ = F_.transpose() * P_inv_ * F_;
    }
    if (type_ == ShapeType::kBox) half_size_ = scale * shape.half_size();
  }

  const Matrix3d& R() const { return R_; }
  double radius() const { return r_; }
  /// Flat disk faces (cylinder caps, cone base): body outward normal e_i and
  /// centre c_i (i < count). Their normals are kinks of the support function.
  int DiskFaces(Vector3d* e, Vector3d* c) const {
    if (type_ == ShapeType::kCylinder) {
      e[0] = Vector3d::UnitX();
      c[0] = Vector3d(half_length_, 0, 0);
      e[1] = -Vector3d::UnitX();
      c[1] = Vector3d(-half_length_, 0, 0);
      return 2;
    }
    if (type_ == ShapeType::kCone) {
      e[0] = Vector3d::UnitX();
      c[0] = Vector3d(0.25 * height_, 0, 0);
      return 1;
    }
    return 0;
  }
  bool curved() const { return type_ != ShapeType::kBox && type_ != ShapeType::kPolytope; }

  // Support point (body frame) in body direction n and the piece it came from
  // (with the piece's projected Hessian if H is given, see Eval).
  Vector3d Support(const Vector3d& n, Part& part, Matrix2d* H = nullptr) const {
    part.feature = 0;
    part.smooth = Smooth::kNone;
    switch (type_) {
      case ShapeType::kSphere:
        part.c.setZero();
        part.smooth = Smooth::kBall;
        break;
      case ShapeType::kCapsule:
        part.c = Vector3d(Sign(n.x()) * half_length_, 0, 0);
        part.feature = n.x() >= 0 ? 1 : 0;
        part.smooth = Smooth::kBall;
        break;
      case ShapeType::kCylinder:
        part.c = Vector3d(Sign(n.x()) * half_length_, 0, 0);
        part.feature = n.x() >= 0 ? 1 : 0;
        part.smooth = Smooth::kDisk;
        break;
      case ShapeType::kCone: {
        const double rho = std::sqrt(n.y() * n.y() + n.z() * n.z());
        const double apex = -0.75 * height_ * n.x();
        const double rim = 0.25 * height_ * n.x() + r_ * rho;
        if (apex > rim) {
          part.c = Vector3d(-0.75 * height_, 0, 0);
          part.feature = 0;
        } else {
          part.c = Vector3d(0.25 * height_, 0, 0);
          part.feature = 1;
          part.smooth = Smooth::kDisk;
        }
        break;
      }
      case ShapeType::kEllipsoid:
        part.c.setZero();
        part.smooth = Smooth::kEllipsoid;
        break;
      case ShapeType::kBox:
        part.c = Vector3d(Sign(n.x()) * half_size_.x(), Sign(n.y()) * half_size_.y(), Sign(n.z()) * half_size_.z());
        part.feature = (n.x() >= 0 ? 1 : 0) | (n.y() >= 0 ? 2 : 0) | (n.z() >= 0 ? 4 : 0);
        break;
      case ShapeType::kPolytope:
      case ShapeType::kPaddedPolygon: {
        const auto& verts = shape_->vertices();
        int best = 0;
        double best_v = -std::numeric_limits<double>::infinity();
        const int nv = static_cast<int>(verts.size());
        for (int i = 0; i < nv; ++i) {
          const double v = n.dot(verts[i]);
          if (v > best_v) {
            best_v = v;
            best = i;
          }
        }
        part.c = scale_ * verts[best];
        part.feature = best;
        if (type_ == ShapeType::kPaddedPolygon) part.smooth = Smooth::kBall;
        break;
      }
    }
    return Eval(part, n, H);
  }

  // Support point of a piece (body frame) in body direction n; if H is given,
  // also the Hessian of the piece's support function projected on the tangent
  // plane, F^T J F (the same for the direction n or -n).
  Vector3d Eval(const Part& part, const Vector3d& n, Matrix2d* H) const {
    Vector3d s = part.c;
    if (H) H->setZero();
    switch (part.smooth) {
      case Smooth::kNone: break;
      case Smooth::kBall: {
        const double nn = n.norm();
        if (nn > 0) {
          const Vector3d nh = n / nn;
          s += r_ * nh;
          if (H) {
            const Vector2d q = F_.transpose() * nh;
            *H = (r_ / nn) * (Matrix2d::Identity() - q * q.transpose());
          }
        } else {
          s.x() += r_;
        }
        break;
      }
      case Smooth::kDisk: {
        const double rho = std::sqrt(n.y() * n.y() + n.z() * n.z());
        if (rho > 0) {
          s.y() += r_ * n.y() / rho;
          s.z() += r_ * n.z() / rho;
          if (H) {
            const Vector2d ft = F_.transpose() * Vector3d(0, -n.z() / rho, n.y() / rho);
            *H = (r_ / rho) * (ft * ft.transpose());
          }
        }
        break;
      }
      case Smooth::kEllipsoid: {
        const Vector3d w = P_inv_ * n;
        const double q = n.dot(w);
        if (q > 0) {
          const double sq = std::sqrt(q);
          s += w / sq;
          if (H) {
            const Vector2d fw = F_.transpose() * w;
            *H = (FPF_ - fw * fw.transpose() / q) / sq;
          }
        } else {
          s.x() += scale_ / std::sqrt(shape_->P()(0, 0));
        }
        break;
      }
    }
    return s;
  }

 private:
  const Shape* shape_ = nullptr;
  ShapeType type_ = ShapeType::kSphere;
  Matrix3d R_ = Matrix3d::Identity();
  Matrix32d F_ = Matrix32d::Zero();
  Matrix3d P_inv_ = Matrix3d::Zero();
  Matrix2d FPF_ = Matrix2d::Zero();
  Vector3d half_size_ = Vector3d::Zero();
  double r_ = 0, half_length_ = 0, height_ = 0, scale_ = 1;
};

// A support point of D with its two shape-space parts.
struct Vertex {
  Vector3d v = Vector3d::Zero();  // a - b, a point of D
  Vector3d a = Vector3d::Zero();  // point of R_A A
  Part pa, pb;
  Matrix2d H = Matrix2d::Zero();  // projected Hessian of the piece (only from SupportH)
};

struct Problem {
  ShapeCtx A, B;
  Vector3d d;    // unit ray direction
  Matrix32d E;   // orthonormal basis of the plane orthogonal to d
  double z_norm = 0;
  double tol = 1e-10;

  void Support(const Vector3d& m, Vertex& out) const {
    const Vector3d nA = A.R().transpose() * m;
    const Vector3d nB = -(B.R().transpose() * m);
    out.a = A.R() * A.Support(nA, out.pa);
    out.v = out.a - B.R() * B.Support(nB, out.pb);
  }
  // Support with the projected Hessian of its piece.
  void SupportH(const Vector3d& m, Vertex& out) const {
    const Vector3d nA = A.R().transpose() * m;
    const Vector3d nB = -(B.R().transpose() * m);
    Matrix2d HB;
    out.a = A.R() * A.Support(nA, out.pa, &out.H);
    out.v = out.a - B.R() * B.Support(nB, out.pb, &HB);
    out.H += HB;
  }
};

// ---------------------------------------------------------------- result

struct Estimate {
  double beta = 0;              // ray length
  Vector3d a = Vector3d::Zero();  // sum lambda_i a_i
  Vector3d m = Vector3d::Zero();  // outward normal (any scale with m . d > 0)
};

void Fill(const Problem& P, const Estimate& e, ScalingStatus status, ScalingResult& r) {
  r.status = status;
  if (!(e.beta > 0) || !std::isfinite(e.beta) || !e.a.allFinite() || !e.m.allFinite()) {
    r.status = ScalingStatus::kNumericalError;
    r.alpha = 0;
    r.p_W.setZero();
    r.n_W.setZero();
    return;
  }
  r.alpha = P.z_norm / e.beta;
  r.p_W = r.alpha * e.a;
  const double mz = e.m.dot(P.d) * P.z_norm;
  if (mz > 0 && std::isfinite(mz)) {
    r.n_W = (r.alpha / mz) * e.m;
  } else {
    r.n_W = P.d / e.beta;  // only reached on degeneracy
    if (r.status == ScalingStatus::kSolved) r.status = ScalingStatus::kNumericalError;
  }
}

// ---------------------------------------------------------------- MPR portal

double Det(const Vector3d& a, const Vector3d& b, const Vector3d& c) { return a.dot(b.cross(c)); }

struct Portal {
  Vertex v[3];  // positively oriented: det(v1, v2, v3) > 0, d in cone(v1, v2, v3)

  Vector3d Normal() const { return (v[1].v - v[0].v).cross(v[2].v - v[0].v); }

  // Barycentric coordinates of the ray crossing (cone coordinates normalised).
  void Barycentric(const Vector3d& d, double lambda[3]) const {
    double c0 = std::max(0.0, Det(d, v[1].v, v[2].v));
    double c1 = std::max(0.0, Det(d, v[2].v, v[0].v));
    double c2 = std::max(0.0, Det(d, v[0].v, v[1].v));
    const double s = c0 + c1 + c2;
    if (!(s > 0)) {
      c0 = c1 = c2 = 1.0 / 3.0;
    } else {
      c0 /= s;
      c1 /= s;
      c2 /= s;
    }
    lambda[0] = c0;
    lambda[1] = c1;
    lambda[2] = c2;
  }

  // Replaces a vertex by w (a point of D beyond the portal plane) so that d
  // stays inside the portal cone.
  void Insert(const Vector3d& d, const Vertex& w) {
    const double p0 = Det(d, v[0].v, w.v);
    const double p1 = Det(d, v[1].v, w.v);
    const double p2 = Det(d, v[2].v, w.v);
    // cone(v0, v1, w): p1 >= 0, p0 <= 0 -> replace v2; cone(v1, v2, w): p2 >= 0,
    // p1 <= 0 -> replace v0; cone(v2, v0, w): p0 >= 0, p2 <= 0 -> replace v1.
    const double m2 = std::min(p1, -p0), m0 = std::min(p2, -p1), m1 = std::min(p0, -p2);
    if (m2 >= 0) {
      v[2] = w;
    } else if (m0 >= 0) {
      v[0] = w;
    } else if (m1 >= 0) {
      v[1] = w;
    } else if (m2 >= m0 && m2 >= m1) {  // rounding: the least violated
      v[2] = w;
    } else if (m0 >= m1) {
      v[0] = w;
    } else {
      v[1] = w;
    }
  }
};

// ---------------------------------------------------------------- Newton stage

constexpr int kBundle = 5;

struct Piece {
  Part pa, pb;
  double lambda = 0;
  int idle = 0;  // consecutive QPs in which the piece was inactive
};

struct PieceEval {
  Vector3d s, a;
  double h = 0;
  Vector2d g;
  Matrix2d H;
};

// The pieces met so far near the solution; the local model of h is their max.
struct Bundle {
  Piece p[kBundle];
  int k = 0;

  int Find(const Part& pa, const Part& pb) const {
    for (int i = 0; i < k; ++i) {
      if (SamePart(p[i].pa, pa) && SamePart(p[i].pb, pb)) return i;
    }
    return -1;
  }
  // Adds a piece unless present; when full, evicts an inactive piece (the one
  // lowest at the last evaluation, given by h), else the lightest.
  void Add(const Part& pa, const Part& pb, double lambda, const PieceEval* pe) {
    const int i = Find(pa, pb);
    if (i >= 0) {
      p[i].lambda += lambda;
      return;
    }
    int slot = k;
    if (k == kBundle) {
      slot = -1;
      for (int j = 0; j < k; ++j) {
        if (p[j].lambda == 0 && (slot < 0 || (pe && pe[j].h < pe[slot].h))) slot = j;
      }
      if (slot < 0) {
        slot = 0;
        for (int j = 1; j < k; ++j) {
          if (p[j].lambda < p[slot].lambda) slot = j;
        }
      }
    } else {
      ++k;
    }
    p[slot].pa = pa;
    p[slot].pb = pb;
    p[slot].lambda = lambda;
    p[slot].idle = 0;
  }
  // Records the QP multipliers and drops the inactive pieces (the line search
  // brings back any that matter).
  void SetLambda(const double* lam, PieceEval* pe) {
    int j = 0;
    for (int i = 0; i < k; ++i) {
      p[i].lambda = lam[i];
      p[i].idle = lam[i] > 0 ? 0 : p[i].idle + 1;
      if (p[i].idle >= 1) continue;
      if (j != i) {
        p[j] = p[i];
        pe[j] = pe[i];
      }
      ++j;
    }
    k = j;
  }
};

// Evaluates the bundle pieces at the direction m; the piece of `known` (the
// support at m, from SupportH) is copied, not recomputed.
void EvalPieces(const Problem& P, const Bundle& S, const Vector3d& m, const Vertex* known, PieceEval* out) {
  const Vector3d nA = P.A.R().transpose() * m;
  const Vector3d nB = -(P.B.R().transpose() * m);
  for (int i = 0; i < S.k; ++i) {
    if (known && SamePart(S.p[i].pa, known->pa) && SamePart(S.p[i].pb, known->pb)) {
      out[i].a = known->a;
      out[i].s = known->v;
      out[i].h = m.dot(known->v);
      out[i].g = P.E.transpose() * known->v;
      out[i].H = known->H;
      continue;
    }
    Matrix2d HA, HB;
    const Vector3d a = P.A.R() * P.A.Eval(S.p[i].pa, nA, &HA);
    const Vector3d b = P.B.R() * P.B.Eval(S.p[i].pb, nB, &HB);
    out[i].a = a;
    out[i].s = a - b;
    out[i].h = m.dot(out[i].s);
    out[i].g = P.E.transpose() * out[i].s;
    out[i].H = HA + HB;
  }
}

// Equality-constrained step for the pieces idx[0..n): min t + du^T H du / 2
// s.t. h_i + g_i . du = t (i in idx). H must be positive definite. Returns
// false if the pieces' gradients are affinely dependent.
bool EqualityStep(const PieceEval* pe, const int* idx, int n, const Matrix2d& H, Vector2d& du, double& t,
                  double* lam) {
  const PieceEval& p0 = pe[idx[0]];
  if (n == 1) {
    const double det = H.determinant();
    if (!(det > 0)) return false;
    du = -Vector2d(H(1, 1) * p0.g.x() - H(0, 1) * p0.g.y(), -H(1, 0) * p0.g.x() + H(0, 0) * p0.g.y()) / det;
    lam[0] = 1;
    t = p0.h + p0.g.dot(du);
    return true;
  }
  if (n == 2) {
    const PieceEval& p1 = pe[idx[1]];
    const Vector2d delta = p0.g - p1.g;
    const double nd = delta.norm();
    if (!(nd > 0)) return false;
    const double eta = p0.h - p1.h;
    const Vector2d e = delta / nd;
    const Vector2d f(-e.y(), e.x());
    const double cff = f.dot(H * f);
    if (!(cff > 0)) return false;
    const double sigma = (-f.dot(p1.g) + (eta / nd) * f.dot(H * e)) / cff;
    du = -(eta / nd) * e + sigma * f;
    lam[0] = -e.dot(H * du + p1.g) / nd;
    lam[1] = 1 - lam[0];
    t = p1.h + p1.g.dot(du);
    return true;
  }
  const PieceEval& p1 = pe[idx[1]];
  const PieceEval& p2 = pe[idx[2]];
  const Vector2d d1 = p0.g - p2.g, d2 = p1.g - p2.g;
  const double det = d1.x() * d2.y() - d1.y() * d2.x();
  if (!(std::abs(det) > 1e-13 * d1.norm() * d2.norm())) return false;
  const Vector2d eta(p0.h - p2.h, p1.h - p2.h);
  du = -Vector2d(d2.y() * eta.x() - d1.y() * eta.y(), -d2.x() * eta.x() + d1.x() * eta.y()) / det;
  const Vector2d rhs = -(p2.g + H * du);
  lam[0] = (d2.y() * rhs.x() - d2.x() * rhs.y()) / det;
  lam[1] = (-d1.y() * rhs.x() + d1.x() * rhs.y()) / det;
  lam[2] = 1 - lam[0] - lam[1];
  t = p2.h + p2.g.dot(du);
  return true;
}

// The Newton (SQP) step of min max_k h_k: the QP
//   min t + du^T H du / 2  s.t.  h_k + g_k . du <= t  (all bundle pieces),
// H = sum lambda_k H_k plus a small proximal term, solved by enumerating the
// active sets (at most 3 pieces are active in 2-D). Fills lambda (0 for
// inactive pieces).
bool QpStep(Bundle& S, const PieceEval* pe, double scale, Vector2d& du, double* lambda) {
  const int k = S.k;
  double wsum = 0;
  for (int i = 0; i < k; ++i) wsum += S.p[i].lambda;
  Matrix2d H = Matrix2d::Zero();
  for (int i = 0; i < k; ++i) {
    const double w = wsum > 0 ? S.p[i].lambda / wsum : 1.0 / k;
    if (w > 0) H += w * pe[i].H;
  }
  H.diagonal().array() += 1e-9 * scale + 1e-9 * H.trace();
  double best_viol = std::numeric_limits<double>::infinity();
  bool found = false;
  const double tol_h = 1e-13 * scale;
  // Tries one active set; true if it solves the QP.
  const auto attempt = [&](const int* idx, int n) {
    Vector2d d_try;
    double t, lam[3];
    if (!EqualityStep(pe, idx, n, H, d_try, t, lam) || !d_try.allFinite()) return false;
    double viol = 0;
    for (int i = 0; i < n; ++i) viol = std::max(viol, -lam[i] * scale);
    for (int j = 0; j < k; ++j) viol = std::max(viol, pe[j].h + pe[j].g.dot(d_try) - t);
    if (viol < best_viol) {
      best_viol = viol;
      du = d_try;
      for (int j = 0; j < k; ++j) lambda[j] = 0;
      for (int i = 0; i < n; ++i) lambda[idx[i]] = std::max(0.0, lam[i]);
      found = true;
    }
    return viol <= tol_h;
  };
  // Primal active-set iterations from the previous active set (usually one or
  // two solves); full enumeration only if they do not settle.
  int idx[3];
  int n0 = 0;
  for (int i = 0; i < k && n0 < 3; ++i) {
    if (S.p[i].lambda > 0) idx[n0++] = i;
  }
  if (n0 == 0) {
    int best = 0;
    for (int i = 1; i < k; ++i) {
      if (pe[i].h > pe[best].h) best = i;
    }
    idx[n0++] = best;
  }
  for (int pass = 0; pass < 6; ++pass) {
    Vector2d d_try;
    double t, lam[3];
    if (!EqualityStep(pe, idx, n0, H, d_try, t, lam) || !d_try.allFinite()) break;
    int worst = 0;
    for (int i = 1; i < n0; ++i) {
      if (lam[i] < lam[worst]) worst = i;
    }
    if (lam[worst] < -1e-12) {
      if (n0 == 1) break;
      for (int i = worst; i + 1 < n0; ++i) idx[i] = idx[i + 1];
      --n0;
      continue;
    }
    int add = -1;
    double viol = tol_h;
    for (int j = 0; j < k; ++j) {
      const double v = pe[j].h + pe[j].g.dot(d_try) - t;
      if (v > viol) {
        viol = v;
        add = j;
      }
    }
    if (add < 0) {
      du = d_try;
      for (int j = 0; j < k; ++j) lambda[j] = 0;
      for (int i = 0; i < n0; ++i) lambda[idx[i]] = std::max(0.0, lam[i]);
      return true;
    }
    if (n0 == 3) break;
    idx[n0++] = add;
  }
  for (int n = 1; n <= std::min(3, k); ++n) {
    // All subsets of size n, in lexicographic order.
    for (int i = 0; i < n; ++i) idx[i] = i;
    for (;;) {
      if (attempt(idx, n)) return true;
      int i = n - 1;
      while (i >= 0 && idx[i] == k - n + i) --i;
      if (i < 0) break;
      ++idx[i];
      for (int j = i + 1; j < n; ++j) idx[j] = idx[j - 1] + 1;
    }
  }
  return found;
}

struct Bounds {
  double low = 0;   // certified lower bound on beta* (MPR portal)
  double up = std::numeric_limits<double>::infinity();  // certified upper bound
};

// The support function of a disk face has a conical kink at the face normal,
// where Newton's method does not apply. Tests whether the ray leaves D through
// the face F_A(m) - b0 (shape A's disk face with world normal m, b0 the
// support point of B) or a0 - F_B(m): if so, the answer is exact.
// Each face is tested at most once per solve (bit 2 * side + i of *tested), and
// only when n_hint is within ~37 degrees of its normal.
bool DiskFaceCheck(const Problem& P, const Vector3d& n_hint, Bounds& bounds, int& iterations, int cap,
                   unsigned* tested, Estimate& est) {
  Vector3d e[2], c[2];
  for (int side = 0; side < 2; ++side) {
    const ShapeCtx& S = side == 0 ? P.A : P.B;
    const int count = S.DiskFaces(e, c);
    for (int i = 0; i < count; ++i) {
      const unsigned bit = 1u << (2 * side + i);
      if (*tested & bit) continue;
      // D's outward normal for this face: R_A e (A) or -R_B e (B).
      const Vector3d m = side == 0 ? Vector3d(S.R() * e[i]) : Vector3d(-(S.R() * e[i]));
      const double md = m.dot(P.d);
      if (!(md > 0.02) || m.dot(n_hint) < 0.8 * n_hint.norm()) continue;
      if (iterations >= cap) return false;
      *tested |= bit;
      ++iterations;
      Vertex w;
      P.Support(m, w);
      const double beta = m.dot(w.v) / md;
      if (beta < bounds.up) bounds.up = beta;
      const Vector3d x = beta * P.d;
      // The disk point that x requires, in the disk's body frame.
      const Vector3d q = side == 0 ? Vector3d(S.R().transpose() * (x + (w.a - w.v))) : Vector3d(S.R().transpose() * (w.a - x));
      Vector3d local = q - c[i];
      const double rho = std::hypot(local.y(), local.z());
      const double R = S.radius();
      MPR_TRACE("  disk face test side %d face %d: rho/R %.6g local.x %.3g\n", side, i, rho / R, local.x());
      if (!(rho <= R * (1 + 1e-12)) || !(std::abs(local.x()) <= 1e-9 * R + 1e-12 * c[i].norm())) continue;
      MPR_TRACE("  disk face hit (side %d face %d)\n", side, i);
      local.x() = 0;
      if (rho > R) local *= R / rho;
      const Vector3d qw = S.R() * (c[i] + local);
      est.beta = beta;
      est.a = side == 0 ? qw : w.a;
      est.m = m;
      return true;
    }
  }
  return false;
}

// Newton stage from the portal with normal n and the support w = S(n).
// On success fills est. iterations is advanced; the iteration cap is respected.
//
// Each iteration: at the current direction m (with the true support and the
// bundle pieces evaluated there), test convergence with the multipliers of the
// previous QP (x = sum lambda_k s_k(m) must lie on the ray and reach the upper
// bound h(m)); otherwise take a safeguarded QP step.
bool NewtonStage(const Problem& P, const Portal* portal, const Vector3d& n, const Vertex& w, Bounds& bounds,
                 int& iterations, int cap, unsigned* faces_tested, Estimate& est) {
  const Vector3d& d = P.d;
  const double nd = n.dot(d);
  if (!(nd > 0)) return false;
  Vector2d u = P.E.transpose() * (n / nd);
  Bundle S;
  double lam[kBundle];
  if (portal) {
    portal->Barycentric(d, lam);
    for (int i = 0; i < 3; ++i) {
      if (lam[i] > 0) S.Add(portal->v[i].pa, portal->v[i].pb, lam[i], nullptr);
    }
  }
  S.Add(w.pa, w.pb, portal ? 0.0 : 1.0, nullptr);
  Vector3d m = d + P.E * u;
  double h_cur = m.dot(w.v);
  const double scale = std::max(h_cur, bounds.low);
  if (!(scale > 0)) return false;
  if (DiskFaceCheck(P, n, bounds, iterations, cap, faces_tested, est)) return true;
  const double slack = std::max(P.tol, 64 * kEps) * scale;

  PieceEval pe[kBundle];
  bool have_lambda = false;  // lambda from a QP solved at the previous point
  Vertex cur;                // the support at m, with its Hessian
  bool have_cur = false;
  // Accepted when the combination point is this close to the ray; beta is then
  // taken as the upper bound h(m), whose error is second order in the residual.
  const double resid_tol = std::max(slack, 1e-11 * scale);
  int limited = 0;  // consecutive steps shortened at a disk axis
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    EvalPieces(P, S, m, have_cur ? &cur : nullptr, pe);
    if (have_lambda) {
      Vector3d x = Vector3d::Zero(), a = Vector3d::Zero();
      double wsum = 0;
      for (int i = 0; i < S.k; ++i) wsum += S.p[i].lambda;
      if (wsum > 0) {
        for (int i = 0; i < S.k; ++i) {
          if (S.p[i].lambda <= 0) continue;
          x += (S.p[i].lambda / wsum) * pe[i].s;
          a += (S.p[i].lambda / wsum) * pe[i].a;
        }
        const double beta_x = x.dot(d);
        const double resid = (x - beta_x * d).norm();
        const double beta = h_cur;
        MPR_TRACE("  newton check: beta %.17g h %.17g resid %.3e\n", beta_x, h_cur, resid);
        // One active piece: h is smooth there and h(m) - beta* = O(resid^2).
        // Several (a kink): the error is first order, so x must certify it:
        // beta* >= x . d - |u| resid.
        int active = 0;
        for (int i = 0; i < S.k; ++i) active += S.p[i].lambda > 0;
        const double slope = 1 + u.norm();
        const bool ok = active == 1 ? resid <= resid_tol && std::abs(h_cur - beta_x) <= slack + slope * resid
                                    : h_cur - beta_x + slope * resid <= slack;
        if (beta > 0 && ok && beta >= bounds.low - slack) {
          est.beta = beta;
          est.a = a;
          est.m = m;
          return true;
        }
      }
    }
    if (iterations >= cap) return false;
    ++iterations;
    if (it > 0 && DiskFaceCheck(P, m, bounds, iterations, cap, faces_tested, est)) return true;
    Vector2d du = Vector2d::Zero();
    if (!QpStep(S, pe, scale, du, lam)) {
      MPR_TRACE("  newton it %d: no QP step (k=%d)\n", it, S.k);
      return false;
    }
    MPR_TRACE("  newton it %d: k=%d h=%.17g |du|=%.3e lam=%.3g %.3g %.3g %.3g %.3g\n", it, S.k, h_cur, du.norm(),
              lam[0], S.k > 1 ? lam[1] : 0.0, S.k > 2 ? lam[2] : 0.0, S.k > 3 ? lam[3] : 0.0,
              S.k > 4 ? lam[4] : 0.0);
    S.SetLambda(lam, pe);
    have_lambda = true;
    // Step length control: at most ~1 rad of normal rotation per step.
    const double umax = kMaxStep * std::sqrt(1 + u.squaredNorm());
    const double dn = du.norm();
    if (dn > umax) du *= umax / dn;
    double step = 1;
    // A disk piece's support function R |n_yz| has a conical kink at the disk
    // axis; near it Newton steps must not jump across: move at most 3/4 of the
    // way towards the axis per step (fraction to the boundary).
    // Applied at most twice in a row: if Newton keeps aiming across the axis the
    // optimum needs other pieces, found by the plain line search.
    if (have_cur && limited < 2) {
      const double step0 = step;
      for (int side = 0; side < 2; ++side) {
        if ((side == 0 ? cur.pa : cur.pb).smooth != Smooth::kDisk) continue;
        const Matrix3d& R = side == 0 ? P.A.R() : P.B.R();
        const Vector3d n0 = R.transpose() * m, dn3 = R.transpose() * (P.E * du);
        const Vector2d yz(n0.y(), n0.z()), dyz(dn3.y(), dn3.z());
        const double toward = -yz.dot(dyz);
        if (toward > 0) step = std::min(step, 0.75 * yz.squaredNorm() / toward);
      }
      limited = step < step0 ? limited + 1 : 0;
    } else {
      limited = 0;
    }
    bool moved = false;
    for (int ls = 0; ls < kMaxLineSearch; ++ls) {
      const Vector2d u_try = u + step * du;
      const Vector3d m_try = d + P.E * u_try;
      Vertex v_try;
      P.SupportH(m_try, v_try);
      const double h_try = m_try.dot(v_try.v);
      if (h_try < bounds.up) bounds.up = h_try;
      const bool known = S.Find(v_try.pa, v_try.pb) >= 0;
      if (h_try <= h_cur + 16 * kEps * scale) {
        u = u_try;
        m = m_try;
        h_cur = h_try;
        cur = v_try;
        have_cur = true;
        if (!known) S.Add(v_try.pa, v_try.pb, 0.0, pe);
        moved = true;
        break;
      }
      if (!known) {
        // The step crossed into a piece the model lacks: add it (kept for the
        // next QP) and shorten the step.
        S.Add(v_try.pa, v_try.pb, 0.0, pe);
        S.p[S.Find(v_try.pa, v_try.pb)].idle = -1;
      }
      step *= 0.5;
    }
    if (!moved) {
      MPR_TRACE("  newton line search failed\n");
      return false;
    }
  }
  return false;
}

}  // namespace

void SolveScalingSupportRaycast(const Shape& A, const Pose& X_WA, double scale_A, const Shape& B, const Pose& X_WB,
                                double scale_B, const ScalingSettings& settings, ScalingResult& result) {
  result.iterations = 0;
  result.n_W.setZero();
  result.p_W.setZero();
  result.alpha = 0;
  // r_A is taken as the origin (the caller passes relative positions).
  const Vector3d z = X_WB.translation() - X_WA.translation();
  Problem P;
  P.z_norm = z.norm();
  if (!(P.z_norm > 0) || !std::isfinite(P.z_norm)) {
    result.status = ScalingStatus::kNumericalError;
    return;
  }
  P.d = z / P.z_norm;
  {
    // Basis of the plane orthogonal to d.
    int k = 0;
    for (int i = 1; i < 3; ++i) {
      if (std::abs(P.d[i]) < std::abs(P.d[k])) k = i;
    }
    const Vector3d e1 = P.d.cross(Vector3d::Unit(k)).normalized();
    P.E.col(0) = e1;
    P.E.col(1) = P.d.cross(e1);
  }
  P.A.Init(A, scale_A, X_WA.rotation(), P.E);
  P.B.Init(B, scale_B, X_WB.rotation(), P.E);
  P.tol = std::isfinite(settings.tolerance) && settings.tolerance > 0 ? settings.tolerance : 1e-10;
  const int cap = std::clamp(settings.max_iterations, 1, kInternalIterationCap);
  const bool curved = P.A.curved() || P.B.curved();
  const Vector3d& d = P.d;
  int& iters = result.iterations;

  // ---- Portal discovery.
  Portal portal;
  Vertex v1;
  P.Support(d, v1);
  ++iters;
  Bounds bounds;
  unsigned faces_tested = 0;
  if (curved && kNewtonFirst) {
    Estimate e;
    if (NewtonStage(P, nullptr, d, v1, bounds, iters, cap, &faces_tested, e)) {
      Fill(P, e, ScalingStatus::kSolved, result);
      return;
    }
  }
  {
    const Vector3d n = v1.v.cross(d);
    if (n.norm() <= 8 * kEps * v1.v.norm()) {
      // The support point in direction d lies on the ray: it is the hit point.
      Estimate e;
      e.beta = v1.v.dot(d);
      e.a = v1.a;
      e.m = d;
      Fill(P, e, ScalingStatus::kSolved, result);
      return;
    }
    Vertex v2;
    P.Support(n, v2);
    // Orientation with d . (v1 x v2) > 0.
    portal.v[0] = v2;
    portal.v[1] = v1;
  }
  bool found = false;
  for (int it = 0; it < kMaxDiscoveryIterations && iters < cap; ++it) {
    ++iters;
    const Vector3d n = portal.v[0].v.cross(portal.v[1].v);
    Vertex v3;
    P.Support(n, v3);
    if (!(n.dot(v3.v) > 0) || !v3.v.allFinite()) break;
    if (Det(d, v3.v, portal.v[0].v) < 0) {
      portal.v[1] = v3;  // d is outside across (v3, v0)
    } else if (Det(d, portal.v[1].v, v3.v) < 0) {
      portal.v[0] = v3;  // d is outside across (v1, v3)
    } else {
      portal.v[2] = v3;
      found = true;
      break;
    }
  }
  if (!found) {
    // No portal (iteration cap, or degeneracy): a feasible fallback. The
    // origin of B is in alpha A for alpha = gauge_A(z) (and symmetrically), so
    // min(gauge_A(z), gauge_B(-z)) >= alpha* with witness r_B (or r_A).
    const double gA = A.Gauge(X_WA.rotation().transpose() * z);
    const double gB = B.Gauge(-(X_WB.rotation().transpose() * z));
    Estimate e;
    const bool use_a = gA <= gB;
    const double g = use_a ? gA : gB;
    e.beta = g > 0 ? P.z_norm / g : 0;
    e.a = use_a ? Vector3d(e.beta * d) : Vector3d::Zero();
    e.m = d;
    Fill(P, e, iters >= cap ? ScalingStatus::kMaxIterations : ScalingStatus::kNumericalError, result);
    return;
  }

  // ---- Refinement.
  Estimate mpr;
  int attempts = kNewtonFirst ? 1 : 0;
  double next_gap = kNewtonFirst ? 1e-2 : 1e300;
  int next_iter = kNewtonFirst ? iters + 4 : iters;
  ScalingStatus status = ScalingStatus::kMaxIterations;
  for (;;) {
    const Vector3d n = portal.Normal();
    const double nn = n.norm();
    const double ndot = n.dot(d);
    if (!(nn > 0) || !(ndot > 0) || !n.allFinite()) {
      status = ScalingStatus::kNumericalError;
      break;
    }
    const double t_low = n.dot(portal.v[0].v) / ndot;
    if (t_low > bounds.low) bounds.low = t_low;
    mpr.beta = t_low;
    mpr.m = n / nn;
    if (iters >= cap) break;
    ++iters;
    Vertex w;
    P.Support(n, w);
    const double t_up = n.dot(w.v) / ndot;
    if (t_up < bounds.up) bounds.up = t_up;
    const double gap = t_up - t_low;
    const double tol_abs = std::max(P.tol, 16 * kEps) * t_low;
    const bool converged = gap <= tol_abs;
    MPR_TRACE("mpr it %d: low %.17g gap %.3e\n", iters, t_low, gap / t_low);
    if (curved && attempts < kMaxNewtonAttempts &&
        (converged ? gap > 1e-3 * tol_abs : (gap <= next_gap * t_low || iters >= next_iter))) {
      ++attempts;
      Estimate e;
      if (NewtonStage(P, &portal, n, w, bounds, iters, cap, &faces_tested, e)) {
        Fill(P, e, ScalingStatus::kSolved, result);
        return;
      }
      next_gap = std::min(next_gap, gap / t_low) * 1e-2;
      next_iter = iters + 6;
    }
    if (converged) {
      status = ScalingStatus::kSolved;
      break;
    }
    // Stagnation: w already in the portal (cannot happen in exact arithmetic).
    bool dup = false;
    for (const auto& pv : portal.v) dup = dup || pv.v == w.v;
    if (dup) {
      status = gap <= 1e3 * tol_abs ? ScalingStatus::kSolved : ScalingStatus::kNumericalError;
      break;
    }
    portal.Insert(d, w);
  }
  {
    double lam[3];
    portal.Barycentric(d, lam);
    mpr.a = lam[0] * portal.v[0].a + lam[1] * portal.v[1].a + lam[2] * portal.v[2].a;
  }
  Fill(P, mpr, status, result);
}

}  // namespace tvcbf::internal
