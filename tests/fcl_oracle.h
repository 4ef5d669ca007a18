#pragma once
// FCL-based reference ("oracle") for the minimum-scaling problem, for tests
// and benchmarks only (header-only; link the `fcl` target).
//
//  * MakeFclShape / MakeFclObject: a tvcbf Shape scaled by alpha about its
//    body origin, at a tvcbf Pose, as an FCL geometry / collision object.
//  * FclDistance: FCL's minimum distance between two (unscaled) shapes.
//  * FclCollide: FCL's boolean test on the scaled shapes.
//  * FclOracleScaling: alpha* from FCL distances of the scaled shapes
//    (safeguarded Newton search + Richardson-extrapolated polish).
//  * CertifyScaling / RefineScalingBounds: FCL-independent rigorous bounds
//    lower <= alpha* <= upper from a normal (support functions) and a point
//    (gauges) of the tvcbf shapes, tightened by local search.
//  * ReferenceScaling: the FCL oracle accepted only where the certificate
//    corroborates it (FCL 0.7 is occasionally wrong, see there).
//  * ShapeToCpp / PoseToCpp: exact C++ reproducers for failure messages.
//
// Accuracy (scaling_fcl_test): analytic cases <= 3e-11 relative; on random
// shapes and poses of all 49 pairs the FCL oracle agrees with the rigorous
// certified lower bound to <= 1e-9 (typically 1e-10) and is invariant under
// swapping A / B and moving the world frame to <= 1e-9. In ~0.2% of random
// configurations FCL itself is wrong (up to tens of percent; its GJK reports
// separation of overlapping shapes); ReferenceScaling detects these and uses
// the certificate instead.
//
// Shape -> FCL conventions: tvcbf/fcl/fcl_geometry.h.
//
// The oracle (see FclOracleScaling) relies on d(alpha) = dist(q, alpha M)
// (q = r_B - r_A, M = R_A A - R_B B) being convex and decreasing on
// [0, alpha*] (partial minimisation of a jointly convex function), so Newton
// from below never overshoots in exact arithmetic and converges
// quadratically (d'(alpha*) = -n.q/alpha* < 0).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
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
#include "tvcbf/fcl/fcl_geometry.h"

namespace tvcbf::fcl_oracle {

// Shape -> FCL conversion lives in the library's fcl module (tvcbf/fcl).
using tvcbf::FclRepresentable;
using tvcbf::FclShape;
using tvcbf::FclTransform;
using tvcbf::MakeFclShape;
using tvcbf::PolytopeFaces;
using tvcbf::ToFcl;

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

/// Support point (world) of an FCL geometry placed at X_WF, along the world
/// direction n (FCL's own support functions; n is normalised here because
/// several of them assume a unit direction).
inline Eigen::Vector3d FclSupport(const FclShape& f, const fcl::Transform3d& X_WF, const Eigen::Vector3d& n_W) {
  const auto* shape = static_cast<const fcl::ShapeBased*>(f.geometry.get());
  const Eigen::Vector3d n_F = X_WF.linear().transpose() * n_W.normalized();
  return X_WF * fcl::detail::getSupport<double>(shape, n_F);
}

inline fcl::detail::GJKSolver_indep<double> MakeGjkSolver(const FclDistanceOptions& options) {
  fcl::detail::GJKSolver_indep<double> solver;
  solver.gjk_tolerance = options.gjk_tolerance;
  solver.gjk_max_iterations = options.gjk_max_iterations;
  return solver;
}

/// FCL's minimum distance between the unscaled shapes A at X_WA and B at X_WB
/// (GST_INDEP with FCL's default tolerances unless told otherwise). Builds the
/// FCL geometry on every call; for repeated queries build it once with
/// MakeFclShape / MakeFclObject.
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
  /// Phase 1 (search) stops when the Newton step is below rel_tolerance *
  /// alpha or the bracket [lower, upper] is that narrow.
  double rel_tolerance = 1e-8;
  /// Phase 2 (polish): Newton steps from alpha_hat (1 - 10 eta) and
  /// alpha_hat (1 - eta), eta = polish_offset, Richardson-combined. Evaluating
  /// FCL's GJK very close to contact is useless (its distances there have
  /// absolute errors ~1e-9 m for curved shapes, and it may report separation
  /// of overlapping shapes); from a relative offset eta the Newton step has
  /// error O(eta^2) (zero for flat contacts).
  double polish_offset = 1e-4;
  /// Distances below min_distance_rel * |r_B - r_A| count as contact: FCL's
  /// GJK may report a round-off-sized positive distance for overlapping shapes.
  double min_distance_rel = 1e-12;
  int max_iterations = 200;
  /// GJK settings for the distance evaluations. FCL's GJK also stops when a
  /// new support point is within sqrt(tolerance) of a recent one, so the
  /// tolerance has to be tiny for curved shapes.
  double gjk_tolerance = 1e-15;
  unsigned int gjk_max_iterations = 2000;
  /// If set, receives one (alpha, distance, slope) row per evaluation
  /// (distance -1: FCL reported contact).
  std::vector<std::array<double, 3>>* trace = nullptr;
};

struct OracleResult {
  bool ok = false;
  double alpha = 0;
  /// Bracket established by the iteration: lower is the largest alpha with a
  /// reported separation, upper the smallest with reported contact (+inf if
  /// none was seen).
  double lower = 0, upper = std::numeric_limits<double>::infinity();
  int iterations = 0;  ///< distance evaluations
  int bisections = 0;  ///< safeguard steps (overshoot or bad slope)
  /// Difference between the polished alpha and a second polish from 10x the
  /// offset, divided by 99 (the expected error of the former if it is
  /// quadratic in the offset).
  double error_estimate = 0;
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();  ///< unit normal from A to B at the last separated evaluation
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< approximate witness point (world)
  std::string message;
};

/// alpha* of (A at X_WA, B at X_WB) from FCL distances of the scaled shapes.
///
/// Phase 1: Newton on d(alpha) from below (each Newton iterate
/// alpha n.q / (n.q - d) is the tangent-plane bound of the Minkowski
/// difference), safeguarded by bisection on the bracket [lower, upper].
/// Phase 2: two Newton steps from alpha_hat (1 - 10 eta) and alpha_hat
/// (1 - eta); the second is the result, their difference the error estimate.
///
/// FCL 0.7's GJK is not trusted blindly: for overlapping shapes it sometimes
/// returns a positive "distance" (seen for boxes and polytopes, from a
/// degenerate simplex projection), and its result depends on the initial
/// direction (a warm start produced false contacts between parallel cylinder
/// ends). A reported separation is accepted only if it is proven and
/// plausible -- the FCL support functions along its normal leave a positive
/// gap, d > min_distance, d' < 0, and d no larger (smaller) than at the
/// current lower bracket for a larger (smaller) alpha, since d is decreasing --
/// otherwise the query is repeated with A and B swapped (a different
/// numerical path), and if that fails too, alpha counts as contact.
inline OracleResult FclOracleScaling(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                                     const OracleOptions& options = {}) {
  OracleResult out;
  const Eigen::Vector3d q = X_WB.translation() - X_WA.translation();
  const double qn = q.norm();
  if (!(qn > 0)) {
    out.ok = true;
    out.alpha = 0;
    out.lower = out.upper = 0;
    out.p_W = X_WA.translation();
    return out;
  }
  fcl::detail::GJKSolver_indep<double> solver;  // no cached guess (see above)
  solver.gjk_tolerance = options.gjk_tolerance;
  solver.gjk_max_iterations = options.gjk_max_iterations;
  const double polish_offset = options.polish_offset;
  const fcl::Transform3d XA = ToFcl(X_WA), XB = ToFcl(X_WB);
  const double d_min = options.min_distance_rel * qn;

  struct Eval {
    bool separated = false;   // proven and plausible
    bool unverified = false;  // plausible and tiny, but the normal too noisy for a proof
    double d = -1, slope = 0;
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // on A, on B (world)
  };
  double lo = 0, d_lo = std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  // Numerical paths: 0 = (A, B), 1 = (B, A), 2 / 3 = (A, B) / (B, A) with the
  // whole scene rotated by a fixed rotation (alpha* is invariant).
  const Eigen::Matrix3d frames[2] = {
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
      Eigen::AngleAxisd(2.1, Eigen::Vector3d(-3, 1, 2).normalized()).toRotationMatrix()};
  // alpha A at r_A and alpha B at r_B are the scene {A at r_A, B at
  // r_A + q / alpha} scaled by alpha about r_A, so the FCL geometry is built
  // once and only B's placement changes: d(alpha) = alpha d~, and the nearest
  // points map back by the same scaling.
  const FclShape fa = MakeFclShape(A), fb = MakeFclShape(B);
  const auto query = [&](double alpha, int path) {
    fcl::Transform3d XBs = XB;
    XBs.translation() = X_WA.translation() + q / alpha;
    fcl::Transform3d TA = XA * fa.X_BF, TB = XBs * fb.X_BF;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // scene rotation about r_A
    if (path >= 2) {
      R = frames[path - 2];
      fcl::Transform3d T = fcl::Transform3d::Identity();
      T.linear() = R;
      T.translation() = X_WA.translation() - R * X_WA.translation();
      TA = T * TA;
      TB = T * TB;
    }
    const bool swap = path % 2 == 1;
    FclDistanceResult r = swap ? FclDistance(fb, TB, fa, TA, solver) : FclDistance(fa, TA, fb, TB, solver);
    if (swap) std::swap(r.p_A, r.p_B);
    Eval e;
    e.d = alpha * r.distance;
    e.a = X_WA.translation() + alpha * (R.transpose() * (r.p_A - X_WA.translation()));
    e.b = X_WA.translation() + alpha * (R.transpose() * (r.p_B - X_WA.translation()));
    const Eigen::Vector3d ab = e.b - e.a;
    const double len = ab.norm();
    if (!(r.separated && e.d > d_min && len > 0)) return e;
    // d(alpha) = dist(q, alpha M), M = R_A A - R_B B; b - a = q - alpha m* with m* unique (a
    // projection), so d' = -n . m* = (d - n . q) / alpha with n = (b - a) / |b - a|.
    e.slope = (e.d - ab.dot(q) / len) / alpha;
    const double slack = 1e-9 * d_lo + d_min;
    const bool monotone = alpha == lo || (alpha > lo ? e.d <= d_lo + slack : e.d >= d_lo - slack);
    // Proof of separation: the plane normal to n between the FCL supports of A
    // along n and of B along -n leaves a positive gap (FCL's GJK sometimes
    // reports a positive distance for overlapping shapes).
    const Eigen::Vector3d nR = R * (ab / len);  // in the (possibly rotated) FCL scene
    const double gap = nR.dot(FclSupport(fb, TB, -nR) - FclSupport(fa, TA, nR));
    e.separated = e.slope < 0 && monotone && gap > 0;
    e.unverified = !e.separated && e.slope < 0 && monotone && e.d < 1e-4 * qn;
    return e;
  };
  // Search: path 0, falling back to path 1. Polish: the smallest distance over
  // all paths (every GJK distance is the norm of a point of the Minkowski
  // difference, i.e. an upper bound, so the minimum is the most accurate).
  const auto evaluate = [&](double alpha, bool all_paths) {
    ++out.iterations;
    Eval e = query(alpha, 0);
    for (int path = 1; path < 4 && (all_paths || !e.separated); ++path) {
      const Eval s = query(alpha, path);
      if (s.separated && (!e.separated || s.d < e.d)) e = s;
      if (!e.separated && !e.unverified && s.unverified) e = s;
      if (!all_paths && path == 1) break;
    }
    if (options.trace) options.trace->push_back({alpha, e.separated ? e.d : -1.0, e.slope});
    return e;
  };

  // Phase 1. Bounding spheres give a strict lower bound to start from.
  double alpha = 0.99 * qn / (A.bounding_radius() + B.bounding_radius());
  Eval last;
  double last_alpha = 0;
  bool found = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    const Eval e = evaluate(alpha, false);
    double next;
    if (e.unverified) {
      // Within ~1e-4 of contact and FCL's normal too noisy to prove the
      // separation: the Newton prediction is good enough for the polish.
      alpha -= e.d / e.slope;
      found = true;
      break;
    }
    if (e.separated) {
      if (alpha >= lo) {
        lo = alpha;
        d_lo = e.d;
      }
      last = e;
      last_alpha = alpha;
      next = alpha - e.d / e.slope;
      if (next - alpha <= options.rel_tolerance * alpha) {
        alpha = std::min(next, hi);
        found = true;
        break;
      }
      if (next >= hi) {
        ++out.bisections;
        next = 0.5 * (alpha + hi);
      }
    } else {
      hi = std::min(hi, alpha);
      ++out.bisections;
      next = 0.5 * (lo + hi);
    }
    if (lo > hi) {
      out.message = "FCL inconsistent: separated at a larger alpha than a contact";
      break;
    }
    if (std::isfinite(hi) && hi - lo <= options.rel_tolerance * hi) {
      alpha = 0.5 * (lo + hi);
      found = true;
      break;
    }
    alpha = next;
  }
  out.lower = lo;
  out.upper = hi;
  out.alpha = alpha;
  if (!found && out.message.empty()) out.message = "oracle did not converge";

  // Phase 2: Newton steps from alpha_hat (1 - 10 eta) and alpha_hat (1 - eta),
  // combined by Richardson extrapolation (the step error is O(eta^2)).
  if (found) {
    const double alpha_hat = alpha;
    double polished[2] = {0, 0};
    const double eta[2] = {10 * polish_offset, polish_offset};
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      const double a = alpha_hat * (1 - eta[k]);
      const Eval e = evaluate(a, true);
      ok = e.separated;
      if (!ok) break;
      polished[k] = a - e.d / e.slope;
      last = e;
      last_alpha = a;
    }
    if (!ok) {
      out.message = "FCL reported contact at a polish point (search result too large?)";
    } else if (std::abs(polished[1] - alpha_hat) > 10 * options.rel_tolerance * alpha_hat + 1e-6 * alpha_hat) {
      out.message = "polished alpha far from the search result";
    } else {
      out.ok = true;
      const double correction = (polished[1] - polished[0]) / 99;
      out.alpha = polished[1] + std::max(0.0, correction);
      out.error_estimate = std::abs(correction);
    }
  }
  if (last_alpha > 0) {
    out.n_W = (last.b - last.a).normalized();
    // Witness: the last nearest points rescaled to the final alpha about their body origins, averaged.
    const double k = out.alpha / last_alpha;
    const Eigen::Vector3d pa = X_WA.translation() + k * (last.a - X_WA.translation());
    const Eigen::Vector3d pb = X_WB.translation() + k * (last.b - X_WB.translation());
    out.p_W = 0.5 * (pa + pb);
  } else {
    out.n_W = q / qn;
    out.p_W = X_WA.translation() + q * (A.bounding_radius() / (A.bounding_radius() + B.bounding_radius()));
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
  const Eigen::Vector3d q = X_WB.translation() - X_WA.translation();
  const Eigen::Vector3d nA = X_WA.rotation().transpose() * n_W, nB = -(X_WB.rotation().transpose() * n_W);
  const double h = nA.dot(A.Support(nA)) + nB.dot(B.Support(nB));
  if (n_W.dot(q) > 0 && h > 0) out.lower = n_W.dot(q) / h;
  out.upper = std::max(A.Gauge(X_WA.rotation().transpose() * (p_W - X_WA.translation())),
                       B.Gauge(X_WB.rotation().transpose() * (p_W - X_WB.translation())));
  return out;
}

struct RefinedBounds {
  double lower = 0, upper = std::numeric_limits<double>::infinity();
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();  ///< normal attaining `lower`
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< point attaining `upper`
  int evaluations = 0;
};

/// Tightens the CertifyScaling bounds, independently of FCL:
///  * lower: maximises n.q / h_M(n), i.e. minimises the convex h_M(n) on the
///    plane n.q = |q|, by the ellipsoid method (subgradient = support point);
///  * upper: minimises the convex max(gauge_A(p), gauge_B(p)) by a pattern
///    search (rotated every step) first on the supporting plane of the best
///    normal, starting from the support points of A and B along it and from
///    p0, then in 3-D.
/// Both results are rigorous bounds whatever the searches do (up to round-off
/// in Support / Gauge); only their tightness depends on them.
inline RefinedBounds RefineScalingBounds(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                                         const Eigen::Vector3d& n0_W, const Eigen::Vector3d& p0_W,
                                         int max_evaluations = 20000) {
  RefinedBounds out;
  const Eigen::Vector3d q = X_WB.translation() - X_WA.translation();
  const double scale = A.bounding_radius() + B.bounding_radius();
  const auto upper = [&](const Eigen::Vector3d& p) {
    ++out.evaluations;
    return std::max(A.Gauge(X_WA.rotation().transpose() * (p - X_WA.translation())),
                    B.Gauge(X_WB.rotation().transpose() * (p - X_WB.translation())));
  };
  // Lower bound: alpha* = max_n n.q / h_M(n) = |q| / min { h_M(n) : n.q^ = 1 },
  // a 2-D convex problem in n = q^ + E u, solved by the ellipsoid method with
  // subgradients E^T s_M(n) (s_M the support point of M): robust on the
  // kinks and narrow valleys of h_M (flat faces, cone generators, edges).
  {
    const Eigen::Vector3d qh = q.normalized();
    const Eigen::Vector3d e1 = qh.unitOrthogonal(), e2 = qh.cross(e1);
    const auto h = [&](const Eigen::Vector3d& n, Eigen::Vector3d* s) {
      ++out.evaluations;
      const Eigen::Vector3d nA = X_WA.rotation().transpose() * n, nB = -(X_WB.rotation().transpose() * n);
      const Eigen::Vector3d sA = A.Support(nA), sB = B.Support(nB);
      if (s) *s = X_WA.rotation() * sA - X_WB.rotation() * sB;  // support point of M = R_A A - R_B B
      return nA.dot(sA) + nB.dot(sB);
    };
    Eigen::Vector2d u = Eigen::Vector2d::Zero();
    if (n0_W.dot(qh) > 1e-3 * n0_W.norm()) {
      const Eigen::Vector3d n0 = n0_W / n0_W.dot(qh);
      u = Eigen::Vector2d(n0.dot(e1), n0.dot(e2));
    }
    Eigen::Matrix2d P = std::pow(1e2 + 10 * u.norm(), 2) * Eigen::Matrix2d::Identity();
    Eigen::Vector3d n_best = qh + u.x() * e1 + u.y() * e2;
    double f_best = h(n_best, nullptr);
    for (int it = 0; it < 3000 && out.evaluations < max_evaluations / 2; ++it) {
      const Eigen::Vector3d n = qh + u.x() * e1 + u.y() * e2;
      Eigen::Vector3d s;
      const double f = h(n, &s);
      if (f < f_best) {
        f_best = f;
        n_best = n;
      }
      const Eigen::Vector2d g(s.dot(e1), s.dot(e2));
      const double gPg = g.dot(P * g);
      if (!(gPg > 0)) break;  // zero subgradient: optimal
      const Eigen::Vector2d Pg = P * g / std::sqrt(gPg);
      u -= Pg / 3;
      P = (4.0 / 3.0) * (P - (2.0 / 3.0) * Pg * Pg.transpose());
      P = 0.5 * (P + P.transpose()).eval();
      if (std::sqrt(P.trace()) < 1e-15 * (1 + u.norm())) break;
    }
    out.lower = f_best > 0 ? q.norm() / f_best : 0.0;
    out.n_W = n_best.normalized();
  }
  constexpr double kGolden = 2.399963229728653;  // golden angle (rad)
  // Upper bound: search over points of the supporting plane of alpha_lower A
  // with the best normal (the contact point lies there; off the plane the
  // gauges form a ridge that a pattern search follows badly), then in 3D.
  {
    const Eigen::Vector3d n = out.n_W;
    const Eigen::Vector3d nA = X_WA.rotation().transpose() * n;
    const Eigen::Vector3d c = X_WA.translation() + out.lower * (X_WA.rotation() * A.Support(nA));  // on the plane
    const auto project = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(x - n.dot(x - c) * n); };
    // The support point of B along -n (unique where B is strictly convex there).
    const Eigen::Vector3d nB = -(X_WB.rotation().transpose() * n);
    const Eigen::Vector3d cb = X_WB.translation() + out.lower * (X_WB.rotation() * B.Support(nB));
    Eigen::Vector3d p = project(p0_W);
    double best = upper(p);
    for (const Eigen::Vector3d& cand : {c, cb, Eigen::Vector3d(0.5 * (c + cb)), p0_W}) {
      const double v = upper(cand);
      if (v < best) {
        best = v;
        p = cand;
      }
    }
    for (int pass = 0; pass < 2; ++pass) {
      const bool planar = pass == 0;
      const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
      double step = 0.05 * scale, phase = 0;
      int fails = 0, iter = 0;
      const int budget = out.evaluations + (max_evaluations - out.evaluations) / (planar ? 2 : 1);
      // Stop once the bracket is closed to round-off.
      while (step > 1e-15 * scale && out.evaluations < budget && best > out.lower * (1 + 1e-14)) {
        bool improved = false;
        ++iter;
        const Eigen::Matrix3d R =
            Eigen::AngleAxisd(kGolden * iter, Eigen::Vector3d(1, 1, 1).normalized()).toRotationMatrix() *
            Eigen::AngleAxisd(0.5 * kGolden * iter, Eigen::Vector3d::UnitX()).toRotationMatrix();
        const int ndirs = planar ? 8 : 14;
        for (int k = 0; k < ndirs && !improved; ++k) {
          Eigen::Vector3d dir;
          if (planar) {
            const double ang = phase + k * (std::numbers::pi / 4);
            dir = std::cos(ang) * e1 + std::sin(ang) * e2;
          } else {
            const int axis = k / 2;  // 3 axes and 4 body diagonals, both signs
            dir = axis < 3 ? Eigen::Vector3d(Eigen::Vector3d::Unit(axis))
                           : Eigen::Vector3d(axis & 1 ? 1 : -1, axis & 2 ? 1 : -1, 1).normalized();
            dir = (k % 2 ? -1.0 : 1.0) * (R * dir);
          }
          const Eigen::Vector3d m = p + step * dir;
          const double v = upper(m);
          if (v < best) {
            best = v;
            p = m;
            improved = true;
          }
        }
        phase += kGolden;
        if (improved) {
          fails = 0;
          step = std::min(2 * step, 0.2 * scale);
        } else if (++fails >= 3) {
          fails = 0;
          step *= 0.5;
        }
      }
    }
    out.upper = best;
    out.p_W = p;
  }
  return out;
}

// ---------------------------------------------------------------- reference

enum class ReferenceSource {
  kFcl,          ///< the FCL oracle, corroborated by the certificate
  kCertificate,  ///< FCL disagreed with a tight certificate; its midpoint is used
  kUnresolved,   ///< FCL disagreed and the certificate is not tight: no reliable value
};

inline std::string_view ReferenceSourceName(ReferenceSource s) {
  switch (s) {
    case ReferenceSource::kFcl: return "fcl";
    case ReferenceSource::kCertificate: return "certificate";
    case ReferenceSource::kUnresolved: return "unresolved";
  }
  return "?";
}

struct ReferenceResult {
  double alpha = 0;
  ReferenceSource source = ReferenceSource::kUnresolved;
  OracleResult fcl;
  RefinedBounds bounds;
};

/// The FCL oracle cross-checked against RefineScalingBounds. FCL 0.7 is
/// sometimes wrong (seen: percent-level errors for axis-aligned cones and for
/// overlapping boxes / polytopes, where its GJK reports a separation), so the
/// FCL value is accepted only if it lies in the certified bracket and within
/// `agree` (relative) of its rigorous lower bound; otherwise a tight
/// certificate (gap <= `tight`) replaces it, and else the case is unresolved.
inline ReferenceResult ReferenceScaling(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB,
                                        double agree = 1e-7, double tight = 1e-9) {
  ReferenceResult out;
  out.fcl = FclOracleScaling(A, X_WA, B, X_WB);
  if ((X_WB.translation() - X_WA.translation()).norm() == 0) {
    out.alpha = 0;
    out.source = ReferenceSource::kFcl;
    out.bounds.lower = out.bounds.upper = 0;
    return out;
  }
  out.bounds = RefineScalingBounds(A, X_WA, B, X_WB, out.fcl.n_W, out.fcl.p_W);
  const double lo = out.bounds.lower, hi = out.bounds.upper, a = out.fcl.alpha;
  const double slack = 1e-9 * hi;
  if (out.fcl.ok && a >= lo - slack && a <= hi + slack && a - lo <= agree * a) {
    out.alpha = a;
    out.source = ReferenceSource::kFcl;
  } else if (hi - lo <= tight * hi) {
    out.alpha = 0.5 * (lo + hi);
    out.source = ReferenceSource::kCertificate;
  } else {
    out.alpha = a;
    out.source = ReferenceSource::kUnresolved;
  }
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
  return "Pose(" + Vec3ToCpp(X.translation()) + ", " + Mat3ToCpp(X.rotation()) + ")";
}

}  // namespace tvcbf::fcl_oracle
