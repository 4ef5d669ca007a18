#pragma once
// Shared test fixtures: one representative shape per primitive type (plus the
// thin board) and a seeded random pose generator.

#include <random>
#include <string>
#include <vector>

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"

namespace tvcbf::testing {

inline Shape TestPolytope() {
  // An irregular octahedron-like polytope (8 faces), origin strictly inside.
  Eigen::MatrixXd A(8, 3);
  A << 1, 1, 1, -1, 1, 1, 1, -1, 1, 1, 1, -1, -1, -1, 1, -1, 1, -1, 1, -1, -1, -1, -1, -1;
  Eigen::VectorXd b(8);
  b << 0.5, 0.6, 0.4, 0.7, 0.55, 0.45, 0.65, 0.5;
  return Shape::Polytope(A, b);
}

inline Shape TestPaddedPolygon() {
  Eigen::MatrixXd C(5, 2);
  C << 1, 0, 0.3, 1, -1, 0.5, -0.4, -1, 0.6, -1;
  Eigen::VectorXd d(5);
  d << 0.3, 0.25, 0.35, 0.2, 0.3;
  return Shape::PaddedPolygon(C, d, 0.08);
}

inline Shape TestEllipsoidGeneral() {
  Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Vector3d ax(0.25, 0.4, 0.6);
  Eigen::Matrix3d P = R * ax.cwiseInverse().cwiseAbs2().asDiagonal() * R.transpose();
  return Shape::EllipsoidFromMatrix(P);
}

struct NamedShape {
  std::string name;
  Shape shape;
};

/// One shape of every type (index = ShapeType order), then extra variants.
inline std::vector<NamedShape> TypeShapes() {
  return {
      {"sphere", Shape::Sphere(0.4)},
      {"capsule", Shape::Capsule(0.15, 0.7)},
      {"cylinder", Shape::Cylinder(0.25, 0.6)},
      {"cone", Shape::Cone(0.8, 0.45)},
      {"ellipsoid", Shape::Ellipsoid(Eigen::Vector3d(0.3, 0.45, 0.2))},
      {"box", Shape::Box(Eigen::Vector3d(0.5, 0.3, 0.7))},
      {"polytope", TestPolytope()},
      {"padded_polygon", TestPaddedPolygon()},
  };
}

inline std::vector<NamedShape> AllTestShapes() {
  auto v = TypeShapes();
  v.push_back({"board", Shape::Box(Eigen::Vector3d(0.9, 0.6, 0.02))});
  v.push_back({"ellipsoid_P", TestEllipsoidGeneral()});
  return v;
}

class PoseSampler {
 public:
  explicit PoseSampler(unsigned seed) : rng_(seed) {}
  Eigen::Vector4d Quaternion() {
    Eigen::Vector4d q(n_(rng_), n_(rng_), n_(rng_), n_(rng_));
    return q / q.norm();
  }
  Eigen::Vector3d Gaussian3(double sigma) { return sigma * Eigen::Vector3d(n_(rng_), n_(rng_), n_(rng_)); }
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Pose Random(const Eigen::Vector3d& centre, double sigma) {
    return Pose::FromPositionQuaternion(centre + Gaussian3(sigma), Quaternion());
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> n_;
};

}  // namespace tvcbf::testing
