#pragma once
// tvcbf shapes as FCL geometry (FCL 0.7), for the simulation harness's
// ground-truth distances and for tests and benchmarks that use FCL as the
// independent reference.
//
// FCL conventions handled here:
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
//  * polytope: fcl::Convex from Shape::vertices() and faces computed from the
//    half-spaces (vertices on each supporting plane, counter-clockwise seen
//    from outside).
//  * padded polygon: not representable in FCL (FclRepresentable() = false).

#include <memory>
#include <vector>

#include <fcl/geometry/collision_geometry.h>
#include <fcl/math/geometry-inl.h>

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"
#include "tvcbf/geometry/triangle_mesh.h"

namespace tvcbf {

/// Whether FCL can represent the primitive (everything but padded polygons).
inline bool FclRepresentable(ShapeType type) { return type != ShapeType::kPaddedPolygon; }

/// Faces of a polytope (or box) in fcl::Convex encoding: for each face its
/// vertex count followed by indices into shape.vertices(), counter-clockwise
/// seen from outside. Throws std::runtime_error on a degenerate face set.
std::vector<int> PolytopeFaces(const Shape& shape, int* num_faces);

/// alpha * shape as an FCL geometry, plus the placement X_BF of the FCL
/// geometry frame F in the body frame B (so X_WF = X_WB * X_BF).
struct FclShape {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d X_BF = fcl::Transform3d::Identity();
};

/// Throws std::invalid_argument for a padded polygon.
FclShape MakeFclShape(const Shape& s, double alpha = 1.0);

/// A triangle mesh (its body frame = the mesh frame) as FCL's BVH model
/// (OBBRSS), for ground-truth distances to the mesh itself.
FclShape MakeFclMesh(const TriangleMesh& mesh);

inline fcl::Transform3d ToFcl(const Pose& X_WB) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = X_WB.rotation();
  X.translation() = X_WB.translation();
  return X;
}

/// World placement of an FCL geometry built by MakeFclShape.
inline fcl::Transform3d FclTransform(const Pose& X_WB, const FclShape& f) { return ToFcl(X_WB) * f.X_BF; }

/// Signed distance between two prebuilt geometries: FCL's minimum distance
/// (GJK, GST_INDEP) when separated; when FCL reports contact, minus FCL's
/// penetration depth (GST_LIBCCD contact), or 0 if FCL gives none.
double FclSignedDistance(const FclShape& a, const Pose& X_WA, const FclShape& b, const Pose& X_WB);

}  // namespace tvcbf
