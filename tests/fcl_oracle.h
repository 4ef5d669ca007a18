#pragma once
// FCL-based reference ("oracle") for the minimum-scaling problem, for tests
// and benchmarks only (header-only; link the `fcl` target).
//
//  * MakeFclShape / MakeFclObject: a tvcbf Shape scaled by alpha about its
//    body origin, at a tvcbf Pose, as an FCL geometry / collision object.
//  * FclDistance: FCL's minimum distance between two (unscaled) shapes.
//  * FclOracleScaling: alpha* by a safeguarded Newton iteration on
//    d(alpha) = FCL distance between alpha*A and alpha*B.
//  * CertifyScaling: solver-independent bounds on alpha* from a normal and a
//    point (support functions and gauges of tvcbf::Shape), used to check the
//    oracle itself.
//  * ShapeToCpp / PoseToCpp: exact C++ reproducers for failure messages.
//
// FCL conventions handled here (FCL 0.7):
//  * capsule / cylinder: axis along the FCL z axis, centred at the midpoint;
//    ours are along body x, centred at the body origin. The FCL frame F is
//    placed in the body with R_BF = [e_y e_z e_x] (F's z = body x).
//  * cone: FCL's apex is at z = +lz/2 and its base at z = -lz/2 (origin at
//    the mid-height, centroid at z = -lz/4); ours has the apex at x = -3h/4,
//    the base at x = +h/4 and the origin at the centroid. So F's z = body -x,
//    R_BF = [e_y -e_z -e_x], and F's origin sits at body x = -h/4 (scaled by
//    alpha together with the shape).
//  * ellipsoid: FCL's is axis-aligned with radii (a, b, c); a general P is
//    diagonalised P = V diag(lambda) V^T (V a rotation), radii 1/sqrt(lambda).
//  * box: FCL takes full edge lengths, as we do.
//  * polytope: fcl::Convex from Shape::vertices() and faces computed here
//    from the half-spaces (vertices on each supporting plane, ordered
//    counter-clockwise seen from outside).
//  * padded polygon: not representable in FCL (FclRepresentable() = false).
//
// The oracle (see FclOracleScaling) relies on d(alpha) being convex and
// decreasing on [0, alpha*] (partial minimisation of a jointly convex
// function), so Newton from below never overshoots in exact arithmetic and
// converges quadratically (d'(alpha*) = -n.q/alpha* < 0).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#endif
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cone.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/detail/gjk_solver_indep.h>
#include <fcl/narrowphase/distance.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"

namespace tvcbf::fcl_oracle {

/// Whether FCL can represent the primitive (everything but padded polygons).
inline bool FclRepresentable(ShapeType type) { return type != ShapeType::kPaddedPolygon; }

/// Faces of a polytope (or box) in fcl::Convex encoding: for each face its
/// vertex count followed by indices into shape.vertices(), counter-clockwise
/// seen from outside. Throws std::runtime_error on a degenerate face set.
inline std::vector<int> PolytopeFaces(const Shape& shape, int* num_faces) {
  const auto& verts = shape.vertices();
  const auto& normals = shape.normals();
  const auto& offsets = shape.offsets();
  double scale = 0;
  for (const auto& v : verts) scale = std::max(scale, v.norm());
  const double eps = 1e-8 * std::max(scale, 1e-300);
  std::vector<int> faces;
  std::vector<std::vector<int>> seen;
  *num_faces = 0;
  for (size_t i = 0; i < normals.size(); ++i) {
    std::vector<int> idx;
    for (size_t k = 0; k < verts.size(); ++k) {
      if (std::abs(normals[i].dot(verts[k]) - offsets[i]) <= eps) idx.push_back(static_cast<int>(k));
    }
    if (idx.size() < 3) continue;  // redundant half-space (touches an edge or a vertex only)
    if (std::find(seen.begin(), seen.end(), idx) != seen.end()) continue;  // duplicate plane
    seen.push_back(idx);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k : idx) c += verts[k];
    c /= static_cast<double>(idx.size());
    const Eigen::Vector3d& n = normals[i];
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    for (int k : idx) {
      const Eigen::Vector3d t = (verts[k] - c) - n.dot(verts[k] - c) * n;
      if (t.norm() > u.norm()) u = t;
    }
    if (!(u.norm() > eps)) throw std::runtime_error("PolytopeFaces: degenerate face");
    u.normalize();
    const Eigen::Vector3d w = n.cross(u);  // (u, w, n) right-handed: increasing angle = CCW from outside
    std::vector<double> angle(verts.size(), 0);
    for (int k : idx) angle[k] = std::atan2((verts[k] - c).dot(w), (verts[k] - c).dot(u));
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return angle[a] < angle[b]; });
    faces.push_back(static_cast<int>(idx.size()));
    faces.insert(faces.end(), idx.begin(), idx.end());
    ++*num_faces;
  }
  if (*num_faces < 4) throw std::runtime_error("PolytopeFaces: fewer than 4 faces");
  return faces;
}

/// alpha * shape as an FCL geometry, plus the placement X_BF of the FCL
/// geometry frame F in the body frame B (so X_WF = X_WB * X_BF).
struct FclShape {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d X_BF = fcl::Transform3d::Identity();
};

inline FclShape MakeFclShape(const Shape& s, double alpha = 1.0) {
  FclShape out;
  Eigen::Matrix3d R_BF = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_BF = Eigen::Vector3d::Zero();
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(), ez = Eigen::Vector3d::UnitZ();
  switch (s.type()) {
    case ShapeType::kSphere:
      out.geometry = std::make_shared<fcl::Sphered>(alpha * s.radius());
      break;
    case ShapeType::kCapsule:
      out.geometry = std::make_shared<fcl::Capsuled>(alpha * s.radius(), alpha * s.length());
      R_BF << ey, ez, ex;
      break;
    case ShapeType::kCylinder:
      out.geometry = std::make_shared<fcl::Cylinderd>(alpha * s.radius(), alpha * s.length());
      R_BF << ey, ez, ex;
      break;
    case ShapeType::kCone:
      // s.radius() is the base radius h tan(half_angle).
      out.geometry = std::make_shared<fcl::Coned>(alpha * s.radius(), alpha * s.height());
      R_BF << ey, -ez, -ex;
      p_BF = Eigen::Vector3d(-0.25 * alpha * s.height(), 0, 0);
      break;
    case ShapeType::kEllipsoid: {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(s.P());
      R_BF = eig.eigenvectors();
      if (R_BF.determinant() < 0) R_BF.col(2) = -R_BF.col(2);
      const Eigen::Vector3d radii = eig.eigenvalues().cwiseSqrt().cwiseInverse();
      out.geometry = std::make_shared<fcl::Ellipsoidd>(alpha * radii);
      break;
    }
    case ShapeType::kBox:
      out.geometry = std::make_shared<fcl::Boxd>(2.0 * alpha * s.half_size());
      break;
    case ShapeType::kPolytope: {
      int num_faces = 0;
      auto faces = std::make_shared<const std::vector<int>>(PolytopeFaces(s, &num_faces));
      auto verts = std::make_shared<std::vector<Eigen::Vector3d>>();
      for (const auto& v : s.vertices()) verts->push_back(alpha * v);
      out.geometry = std::make_shared<fcl::Convexd>(std::shared_ptr<const std::vector<Eigen::Vector3d>>(verts),
                                                    num_faces, faces, /*throw_if_invalid=*/true);
      break;
    }
    case ShapeType::kPaddedPolygon:
      throw std::invalid_argument("fcl_oracle: padded polygons cannot be represented in FCL");
  }
  out.geometry->computeLocalAABB();
  out.X_BF.linear() = R_BF;
  out.X_BF.translation() = p_BF;
  return out;
}

inline fcl::Transform3d ToFcl(const Pose& X_WB) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = X_WB.R_WB;
  X.translation() = X_WB.p_WB;
  return X;
}

/// World placement of an FCL geometry built by MakeFclShape.
inline fcl::Transform3d FclTransform(const Pose& X_WB, const FclShape& f) { return ToFcl(X_WB) * f.X_BF; }

/// alpha * shape at X_WB as an FCL collision object.
inline fcl::CollisionObjectd MakeFclObject(const Shape& s, const Pose& X_WB, double alpha = 1.0) {
  FclShape f = MakeFclShape(s, alpha);
  return fcl::CollisionObjectd(f.geometry, FclTransform(X_WB, f));
}

// ------------------------------------------------------------------ distance

struct FclDistanceOptions {
  /// GJK tolerance (FCL's default is 1e-6).
  double gjk_tolerance = 1e-6;
  /// GJK iteration cap (FCL's default is 128).
  unsigned int gjk_max_iterations = 128;
};

struct FclDistanceResult {
  /// FCL's minimum distance (> 0 separated); FCL reports -1 when the GJK
  /// detects an intersection (or fails).
  double distance = -1;
  bool separated = false;
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();  ///< nearest point on A (world)
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();  ///< nearest point on B (world)
};

/// FCL distance between prebuilt geometries (GST_INDEP, nearest points).
inline FclDistanceResult FclDistance(const FclShape& fa, const fcl::Transform3d& X_WFa, const FclShape& fb,
                                     const fcl::Transform3d& X_WFb,
                                     const fcl::detail::GJKSolver_indep<double>& solver) {
  fcl::DistanceRequestd request(/*enable_nearest_points=*/true, /*enable_signed_distance=*/false,
                                /*rel_err=*/0.0, /*abs_err=*/0.0, /*distance_tolerance=*/solver.gjk_tolerance,
                                fcl::GST_INDEP);
  fcl::DistanceResultd result;
  fcl::distance(fa.geometry.get(), X_WFa, fb.geometry.get(), X_WFb, &solver, request, result);
  FclDistanceResult out;
  out.distance = result.min_distance;
  out.separated = result.min_distance > 0;
  out.p_A = result.nearest_points[0];
  out.p_B = result.nearest_points[1];
  return out;
}

inline fcl::detail::GJKSolver_indep<double> MakeGjkSolver(const FclDistanceOptions& options) {
  fcl::detail::GJKSolver_indep<double> solver;
  solver.gjk_tolerance = options.gjk_tolerance;
  solver.gjk_max_iterations = options.gjk_max_iterations;
  return solver;
}

/// FCL's minimum distance between the unscaled shapes A at X_WA and B at X_WB.
inline FclDistanceResult FclDistance(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                                     const FclDistanceOptions& options = {}) {
  const FclShape fa = MakeFclShape(A), fb = MakeFclShape(B);
  return FclDistance(fa, FclTransform(X_WA, fa), fb, FclTransform(X_WB, fb), MakeGjkSolver(options));
}

/// FCL's boolean collision test (GST_INDEP) of alpha*A and alpha*B.
inline bool FclCollide(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB, double alpha = 1.0,
                       double gjk_tolerance = 1e-12) {
  const FclShape fa = MakeFclShape(A, alpha), fb = MakeFclShape(B, alpha);
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.gjk_tolerance = gjk_tolerance;
  fcl::CollisionResultd result;
  fcl::collide(fa.geometry.get(), FclTransform(X_WA, fa), fb.geometry.get(), FclTransform(X_WB, fb), request,
               result);
  return result.isCollision();
}

// ------------------------------------------------------------------- oracle

struct OracleOptions {
  /// Stop when the Newton step is below rel_tolerance * alpha (the error of
  /// the returned alpha is then O(step^2) plus the GJK distance error / |d'|).
  double rel_tolerance = 1e-11;
  int max_iterations = 100;
  /// GJK settings for the distance evaluations. FCL's GJK stops when a new
  /// support point is within sqrt(tolerance) of a previous one, so the
  /// tolerance has to be tiny for curved shapes.
  double gjk_tolerance = 1e-15;
  unsigned int gjk_max_iterations = 2000;
};

struct OracleResult {
  bool ok = false;
  double alpha = 0;
  /// Bracket established by the iteration: d(lower) > 0 was observed; upper
  /// is +inf unless an evaluation reported contact.
  double lower = 0, upper = std::numeric_limits<double>::infinity();
  int iterations = 0;       ///< Newton / bisection steps
  int bisections = 0;       ///< safeguard steps (overshoot or bad slope)
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();  ///< unit normal from A to B at the last separated evaluation
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< approximate witness point (world)
  std::string message;
};

/// alpha* of (A at X_WA, B at X_WB) from FCL distances of the scaled shapes.
inline OracleResult FclOracleScaling(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                                     const OracleOptions& options = {}) {
  OracleResult out;
  const Eigen::Vector3d q = X_WB.p_WB - X_WA.p_WB;
  const double qn = q.norm();
  if (!(qn > 0)) {
    out.ok = true;
    out.alpha = 0;
    out.lower = out.upper = 0;
    out.p_W = X_WA.p_WB;
    return out;
  }
  fcl::detail::GJKSolver_indep<double> solver;
  solver.gjk_tolerance = options.gjk_tolerance;
  solver.gjk_max_iterations = options.gjk_max_iterations;
  solver.enable_cached_guess = true;
  solver.cached_guess = Eigen::Vector3d::UnitX();
  const fcl::Transform3d XA = ToFcl(X_WA), XB = ToFcl(X_WB);

  struct Eval {
    bool separated;
    double d, slope;
    Eigen::Vector3d a, b;
  };
  const auto evaluate = [&](double alpha) {
    const FclShape fa = MakeFclShape(A, alpha), fb = MakeFclShape(B, alpha);
    const FclDistanceResult r = FclDistance(fa, XA * fa.X_BF, fb, XB * fb.X_BF, solver);
    Eval e{r.separated, r.distance, 0, r.p_A, r.p_B};
    if (e.separated) {
      // d(alpha) = dist(q, alpha M), M = R_A A - R_B B; b - a = q - alpha m* with m* unique (a
      // projection), so d' = -n . m* = (d - n . q) / alpha with n = (b - a) / |b - a|.
      const Eigen::Vector3d ab = r.p_B - r.p_A;
      const double len = ab.norm();
      if (len > 0) e.slope = (r.distance - ab.dot(q) / len) / alpha;
    }
    return e;
  };

  // Bounding spheres give a strict lower bound.
  double alpha = 0.99 * qn / (A.bounding_radius() + B.bounding_radius());
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  Eval last{};
  bool have_last = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    out.iterations = it + 1;
    const Eval e = evaluate(alpha);
    double next;
    if (e.separated && e.d > 0) {
      lo = std::max(lo, alpha);
      last = e;
      have_last = true;
      if (!(e.slope < 0)) {
        // Should not happen (d is strictly decreasing); fall back to bisection/doubling.
        ++out.bisections;
        next = std::isfinite(hi) ? 0.5 * (alpha + hi) : 2 * alpha;
      } else {
        const double step = -e.d / e.slope;
        next = alpha + step;
        if (step <= options.rel_tolerance * alpha) {
          out.ok = true;
          out.alpha = next;
          break;
        }
        if (next >= hi) {
          ++out.bisections;
          next = 0.5 * (alpha + hi);
        }
      }
    } else {
      // Contact reported at alpha: alpha >= alpha* (up to the GJK tolerance).
      hi = std::min(hi, alpha);
      ++out.bisections;
      if (hi - lo <= options.rel_tolerance * hi) {
        out.ok = true;
        out.alpha = 0.5 * (lo + hi);
        break;
      }
      next = 0.5 * (lo + hi);
    }
    alpha = next;
  }
  out.lower = lo;
  out.upper = hi;
  if (!out.ok) {
    out.alpha = alpha;
    out.message = "oracle did not converge";
  }
  if (have_last) {
    const Eigen::Vector3d ab = last.b - last.a;
    if (ab.norm() > 0) out.n_W = ab.normalized();
    // Witness: the nearest points rescaled to the final alpha, averaged.
    const double a_last = lo > 0 ? lo : out.alpha;
    const double k = out.alpha / a_last;
    const Eigen::Vector3d pa = X_WA.p_WB + k * (last.a - X_WA.p_WB);
    const Eigen::Vector3d pb = X_WB.p_WB + k * (last.b - X_WB.p_WB);
    out.p_W = 0.5 * (pa + pb);
  } else {
    out.p_W = X_WA.p_WB + q * (A.bounding_radius() / (A.bounding_radius() + B.bounding_radius()));
  }
  return out;
}

// ------------------------------------------------------------ certificates

struct ScalingBounds {
  double lower = 0;  ///< n.q / h_M(n) (0 if n.q <= 0)
  double upper = std::numeric_limits<double>::infinity();  ///< max gauge of p in A and B
};

/// Bounds on alpha* that hold for any normal n_W and point p_W:
///   alpha* >= n.q / (h_{R_A A}(n) + h_{R_B B}(-n)),  q = r_B - r_A,
///   alpha* <= max(gauge_A(R_A^T (p - r_A)), gauge_B(R_B^T (p - r_B))).
inline ScalingBounds CertifyScaling(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                                    const Eigen::Vector3d& n_W, const Eigen::Vector3d& p_W) {
  ScalingBounds out;
  const Eigen::Vector3d q = X_WB.p_WB - X_WA.p_WB;
  const Eigen::Vector3d nA = X_WA.R_WB.transpose() * n_W, nB = -(X_WB.R_WB.transpose() * n_W);
  const double h = nA.dot(A.Support(nA)) + nB.dot(B.Support(nB));
  if (n_W.dot(q) > 0 && h > 0) out.lower = n_W.dot(q) / h;
  out.upper = std::max(A.Gauge(X_WA.R_WB.transpose() * (p_W - X_WA.p_WB)),
                       B.Gauge(X_WB.R_WB.transpose() * (p_W - X_WB.p_WB)));
  return out;
}

// --------------------------------------------------------------- printing

inline std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

inline std::string Vec3ToCpp(const Eigen::Vector3d& v) {
  return "Eigen::Vector3d(" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + ")";
}

inline std::string Mat3ToCpp(const Eigen::Matrix3d& M) {
  std::string s = "(Eigen::Matrix3d() << ";
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s += Num(M(i, j)) + (i == 2 && j == 2 ? "" : ", ");
  }
  return s + ").finished()";
}

/// A C++ expression constructing an equivalent tvcbf::Shape.
inline std::string ShapeToCpp(const Shape& s) {
  switch (s.type()) {
    case ShapeType::kSphere: return "Shape::Sphere(" + Num(s.radius()) + ")";
    case ShapeType::kCapsule: return "Shape::Capsule(" + Num(s.radius()) + ", " + Num(s.length()) + ")";
    case ShapeType::kCylinder: return "Shape::Cylinder(" + Num(s.radius()) + ", " + Num(s.length()) + ")";
    case ShapeType::kCone: return "Shape::Cone(" + Num(s.height()) + ", " + Num(s.half_angle()) + ")";
    case ShapeType::kEllipsoid: return "Shape::EllipsoidFromMatrix(" + Mat3ToCpp(s.P()) + ")";
    case ShapeType::kBox: return "Shape::Box(" + Vec3ToCpp(2.0 * s.half_size()) + ")";
    case ShapeType::kPolytope: {
      const int m = s.num_halfspaces();
      std::string a = "(Eigen::MatrixXd(" + std::to_string(m) + ", 3) << ";
      std::string b = "(Eigen::VectorXd(" + std::to_string(m) + ") << ";
      for (int i = 0; i < m; ++i) {
        const auto& n = s.normals()[i];
        a += Num(n.x()) + ", " + Num(n.y()) + ", " + Num(n.z()) + (i + 1 < m ? ", " : "");
        b += Num(s.offsets()[i]) + (i + 1 < m ? ", " : "");
      }
      return "Shape::Polytope(" + a + ").finished(), " + b + ").finished())";
    }
    case ShapeType::kPaddedPolygon: {
      const int m = s.num_halfspaces();
      std::string c = "(Eigen::MatrixXd(" + std::to_string(m) + ", 2) << ";
      std::string d = "(Eigen::VectorXd(" + std::to_string(m) + ") << ";
      for (int i = 0; i < m; ++i) {
        const auto& n = s.normals()[i];
        c += Num(n.x()) + ", " + Num(n.y()) + (i + 1 < m ? ", " : "");
        d += Num(s.offsets()[i]) + (i + 1 < m ? ", " : "");
      }
      return "Shape::PaddedPolygon(" + c + ").finished(), " + d + ").finished(), " + Num(s.radius()) + ")";
    }
  }
  return "?";
}

/// A C++ expression constructing the same tvcbf::Pose (rotation matrix verbatim).
inline std::string PoseToCpp(const Pose& X) {
  return "Pose(" + Vec3ToCpp(X.p_WB) + ", " + Mat3ToCpp(X.R_WB) + ")";
}

}  // namespace tvcbf::fcl_oracle
