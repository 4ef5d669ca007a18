#include "tvcbf/fcl/fcl_geometry.h"
#include "tvcbf/fcl/distance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cone.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include "tvcbf/common/check.h"

namespace tvcbf {

std::vector<int> PolytopeFaces(const Shape& shape, int* num_faces) {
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

FclShape MakeFclMesh(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(tris.size()), static_cast<int>(mesh.vertices.size()));
  model->addSubModel(mesh.vertices, tris);
  model->endModel();
  model->computeLocalAABB();
  FclShape f;
  f.geometry = model;
  return f;
}

FclShape MakeFclShape(const Shape& s, double alpha) {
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
      ThrowInputError("MakeFclShape:", "padded polygons cannot be represented in FCL");
  }
  out.geometry->computeLocalAABB();
  out.X_BF.linear() = R_BF;
  out.X_BF.translation() = p_BF;
  return out;
}

namespace {

// FCL's distance query and, when it finds no positive distance, its collision
// query with libccd for the penetration depth: the one recipe of
// FclSignedDistance and SignedDistance.
struct FclPairQuery {
  fcl::DistanceResultd distance;
  fcl::CollisionResultd collision;  ///< queried only when not separated
  bool separated = false;
};

FclPairQuery QueryPair(const FclShape& a, const Pose& X_WA, const FclShape& b, const Pose& X_WB, bool nearest_points) {
  const fcl::Transform3d Xa = FclTransform(X_WA, a), Xb = FclTransform(X_WB, b);
  fcl::DistanceRequestd request(nearest_points, /*enable_signed_distance=*/false, 0.0, 0.0, 1e-6, fcl::GST_INDEP);
  FclPairQuery q;
  fcl::distance(a.geometry.get(), Xa, b.geometry.get(), Xb, request, q.distance);
  q.separated = q.distance.min_distance > 0;
  if (!q.separated) {
    fcl::CollisionRequestd creq(/*num_max_contacts=*/1, /*enable_contact=*/true);
    creq.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::collide(a.geometry.get(), Xa, b.geometry.get(), Xb, creq, q.collision);
  }
  return q;
}

}  // namespace

double FclSignedDistance(const FclShape& a, const Pose& X_WA, const FclShape& b, const Pose& X_WB) {
  const FclPairQuery q = QueryPair(a, X_WA, b, X_WB, /*nearest_points=*/false);
  if (q.separated) return q.distance.min_distance;
  if (q.collision.numContacts() > 0) return -std::abs(q.collision.getContact(0).penetration_depth);
  return 0.0;
}

SignedDistanceResult SignedDistance(const Shape& A, const Pose& X_WA, const Shape& B, const Pose& X_WB) {
  RequireRigid(X_WA, "X_WA");
  RequireRigid(X_WB, "X_WB");
  TVCBF_THROW_UNLESS(FclRepresentable(A.type()), "A", "must not be a padded_polygon (FCL has no such shape)");
  TVCBF_THROW_UNLESS(FclRepresentable(B.type()), "B", "must not be a padded_polygon (FCL has no such shape)");
  const FclPairQuery q = QueryPair(MakeFclShape(A), X_WA, MakeFclShape(B), X_WB, /*nearest_points=*/true);
  SignedDistanceResult r;
  if (q.separated) {
    r.distance = q.distance.min_distance;
    r.p_A = q.distance.nearest_points[0];  // world frame (FCL >= 0.6)
    r.p_B = q.distance.nearest_points[1];
    return r;
  }
  r.contact = true;
  if (q.collision.numContacts() == 0) {
    r.p_A = r.p_B = q.distance.nearest_points[0];
    return r;
  }
  // FCL's contact point is solver-specific (not the middle of the overlap):
  // the witnesses are the shapes' support points along the contact normal.
  const fcl::Contactd& c = q.collision.getContact(0);
  const Eigen::Vector3d n = c.normal.normalized();
  r.distance = -std::abs(c.penetration_depth);
  r.p_A = X_WA.ToWorld(A.Support(X_WA.rotation().transpose() * n));
  r.p_B = X_WB.ToWorld(B.Support(-(X_WB.rotation().transpose() * n)));
  return r;
}

}  // namespace tvcbf
