#pragma once
// Convex hulls of point sets (qhull) and their polytope primitives: how a
// collision mesh becomes a tvcbf shape (docs/robots.md).
//
//   ConvexHull hull = ComputeConvexHull(mesh_vertices);        // exact hull, facets merged
//   HullPolytope p = PolytopeFromHull(hull, kDefaultHullMaxFaces);
//   // p.shape: a polytope in a frame at p.p_MC (inside the hull), p.hausdorff: its error
//
// The hull's facet planes are n . x <= offset with unit outward n and the
// offset the largest n . p over every input point, so every point satisfies
// every facet inequality (containment is exact up to rounding, not up to
// qhull's merge tolerance).
//
// A hull with more facets than the budget (a polytope has at most
// kMaxHalfspaces = 32 half-spaces) is replaced by a conservative outer
// approximation: the intersection of the hull's bounding box planes and the
// hull facet planes chosen greedily, each time the plane that cuts off the
// approximation vertex farthest outside the hull. Every chosen plane is a
// supporting plane of the hull, so the approximation contains the hull. Its
// Hausdorff distance to the hull is max over the approximation's vertices of
// the distance to the hull (the distance to a convex set is convex, so the
// maximum over a polytope is at a vertex), computed exactly from the hull's
// facets.
//
// A shape contains its body origin and scales about it, so the polytope's
// body frame is placed at the hull's volume centroid: p.p_MC, in the frame of
// the input points (the mesh frame M). Bad input (fewer than 4 points,
// non-finite coordinates, a flat point set, a budget out of range) throws
// InputError naming the field and the value.

#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/geometry/shape.h"

namespace tvcbf {

/// Smallest and default face budget of a hull polytope (the default is the
/// polytope maximum).
inline constexpr int kMinHullMaxFaces = 6;
inline constexpr int kDefaultHullMaxFaces = kMaxHalfspaces;

struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;  ///< the hull's vertices (input coordinates)
  std::vector<Eigen::Vector3d> normals;   ///< per facet, unit outward normal
  std::vector<double> offsets;            ///< per facet: n . x <= offset holds for every input point
  std::vector<std::vector<int>> facets;   ///< per facet, its vertices (indices into vertices) in cyclic order
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< volume centroid (strictly inside)
  double volume = 0;
  int num_facets() const { return static_cast<int>(normals.size()); }
};

/// The convex hull of `points` (qhull, coplanar facets merged). `field`
/// names the points in messages.
ConvexHull ComputeConvexHull(std::span<const Eigen::Vector3d> points, std::string_view field = "points");

/// Euclidean distance from p to the hull (0 inside).
double DistanceToHull(const ConvexHull& hull, const Eigen::Vector3d& p);

struct HullPolytope {
  Shape shape = Shape::Sphere(1);          ///< the polytope, in its body frame C
  Eigen::Vector3d p_MC = Eigen::Vector3d::Zero();  ///< C's origin in the input frame M (C is axis-aligned with M)
  int hull_facets = 0;                     ///< facets of the exact hull
  bool approximated = false;               ///< true: an outer approximation within the budget
  double hausdorff = 0;                    ///< Hausdorff distance polytope -> hull (0: exact)
};

/// The hull as a polytope primitive with at most max_faces half-spaces
/// (6 <= max_faces <= kMaxHalfspaces: the approximation starts from the six
/// bounding-box planes).
HullPolytope PolytopeFromHull(const ConvexHull& hull, int max_faces = kDefaultHullMaxFaces);

/// ComputeConvexHull followed by PolytopeFromHull.
HullPolytope HullPolytopeOf(std::span<const Eigen::Vector3d> points, int max_faces = kDefaultHullMaxFaces,
                            std::string_view field = "points");

}  // namespace tvcbf
