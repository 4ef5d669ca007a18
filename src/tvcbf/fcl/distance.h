#pragma once
// Ground truth: the signed distance between two shapes with its witness
// points, computed by FCL 0.7 (the library's independent reference for
// contact; tvcbf's own alpha* is a scaling, not a distance). No FCL header
// is needed to call it.

#include <Eigen/Core>

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"

namespace tvcbf {

/// Separated (distance > 0): FCL's nearest points p_A on A and p_B on B,
/// world frame, distance = |p_B - p_A|. In contact (`contact`): distance =
/// -d with FCL's penetration depth d, and with FCL's contact normal n (from A
/// to B) the deepest points p_A = A's support point along n and p_B = B's
/// along -n; a touching pair with no depth reported has distance 0 and
/// p_A = p_B.
struct SignedDistanceResult {
  double distance = 0;
  Eigen::Vector3d p_A = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
  bool contact = false;
};

/// Builds the FCL geometries and queries them (for many queries of the same
/// shapes, build them once: fcl_geometry.h). Throws InputError naming the
/// argument for a non-rigid pose or a padded polygon (FCL has none).
SignedDistanceResult SignedDistance(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB);

}  // namespace tvcbf
