#pragma once
// Convex primitives in their body frames (DCOL conventions, facts.md section 2).
//
// Every shape contains its body origin in its interior and scales uniformly
// about that origin: alpha * S = {alpha x : x in S}.
//
//  sphere(radius)                  |x| <= radius
//  capsule(radius, length)         within radius of the segment x in [-length/2, length/2] on body x
//  cylinder(radius, length)        |x_x| <= length/2, |(x_y, x_z)| <= radius
//  cone(height, half_angle)        apex at x = -3h/4, base disk at x = +h/4 (origin at the centroid)
//  ellipsoid(semi_axes) or (P)     x^T P x <= 1, P symmetric positive definite
//  box(size)                       |x_i| <= size_i / 2 (size = full edge lengths)
//  polytope(A, b)                  A x <= b, bounded, b > 0 (origin strictly inside)
//  padded_polygon(C, d, radius)    within radius of {[y; 0] : C y <= d}, bounded, d > 0
//
// Construction validates every parameter and throws std::invalid_argument
// whose message names the field and the offending value.

#include <string_view>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

enum class ShapeType { kSphere, kCapsule, kCylinder, kCone, kEllipsoid, kBox, kPolytope, kPaddedPolygon };

inline constexpr int kNumShapeTypes = 8;

/// Largest number of half-spaces of a polytope or edges of a padded polygon
/// (keeps the conic solver fixed-size).
inline constexpr int kMaxHalfspaces = 32;

std::string_view ShapeTypeName(ShapeType type);

inline constexpr EnumNames<ShapeType, 8> kShapeTypeNames{{{ShapeType::kSphere, "sphere"}, {ShapeType::kCapsule, "capsule"}, {ShapeType::kCylinder, "cylinder"}, {ShapeType::kCone, "cone"}, {ShapeType::kEllipsoid, "ellipsoid"}, {ShapeType::kBox, "box"}, {ShapeType::kPolytope, "polytope"}, {ShapeType::kPaddedPolygon, "padded_polygon"}}};
constexpr const auto& NamesOf(ShapeType) { return kShapeTypeNames; }

/// The parameters of a shape type as files and bindings name them, in
/// documentation order (e.g. {"radius", "length"} for a capsule; a box's
/// "size" is its full edge lengths, a polytope's "A", "b" are A x <= b).
std::span<const std::string_view> ShapeParameterNames(ShapeType type);

class Shape {
 public:
  static Shape Sphere(double radius);
  static Shape Capsule(double radius, double length);
  static Shape Cylinder(double radius, double length);
  static Shape Cone(double height, double half_angle);
  static Shape Ellipsoid(const Eigen::Vector3d& semi_axes);
  static Shape EllipsoidFromMatrix(const Eigen::Matrix3d& P);
  static Shape Box(const Eigen::Vector3d& size);
  static Shape Polytope(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);
  static Shape PaddedPolygon(const Eigen::MatrixXd& C, const Eigen::VectorXd& d, double radius);

  ShapeType type() const { return type_; }
  std::string_view type_name() const { return ShapeTypeName(type_); }

  /// A point of the shape (body frame) maximising n . x; n need not be unit,
  /// n = 0 returns some point of the shape.
  Eigen::Vector3d Support(const Eigen::Vector3d& n_B) const;

  /// Gauge (Minkowski functional): the least alpha >= 0 with x in alpha * S.
  double Gauge(const Eigen::Vector3d& x_B) const;

  /// Radius of the smallest origin-centred ball containing the shape.
  double bounding_radius() const { return bounding_radius_; }
  /// Radius of the largest origin-centred ball contained in the shape (> 0:
  /// the origin is strictly inside every shape): sphere, capsule, padded
  /// polygon r; cylinder min(r, L/2); box the smallest half size; ellipsoid
  /// the smallest semi-axis; cone min(h/4, 3h/4 sin(half_angle)); polytope
  /// the smallest (normalised) offset. Equivalently min over unit u of the
  /// support function; with bounding_radius() it brackets the gauge:
  /// |x| / bounding_radius() <= Gauge(x) <= |x| / inscribed_radius().
  double inscribed_radius() const { return inscribed_radius_; }

  // Parameters (meaning depends on the type; unused ones are zero).
  double radius() const { return radius_; }
  double length() const { return length_; }
  double height() const { return height_; }
  double half_angle() const { return half_angle_; }
  double tan_half_angle() const { return tan_half_angle_; }
  /// Ellipsoid: P, its inverse, and an upper-triangular U with P = U^T U.
  const Eigen::Matrix3d& P() const { return P_; }
  const Eigen::Matrix3d& P_inv() const { return P_inv_; }
  const Eigen::Matrix3d& U() const { return U_; }
  /// Box: half edge lengths.
  const Eigen::Vector3d& half_size() const { return half_size_; }
  /// Polytope (and box): rows of A and entries of b. Padded polygon: rows of C
  /// (first two components used, third zero) and entries of d.
  const std::vector<Eigen::Vector3d>& normals() const { return normals_; }
  const std::vector<double>& offsets() const { return offsets_; }
  /// Polytope and box: vertices. Padded polygon: polygon vertices [y; 0],
  /// counter-clockwise.
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  int num_halfspaces() const { return static_cast<int>(offsets_.size()); }

 private:
  explicit Shape(ShapeType t) : type_(t) {}
  void FinishPolytope();
  void FinishPolygon();

  ShapeType type_;
  double radius_ = 0, length_ = 0, height_ = 0, half_angle_ = 0, tan_half_angle_ = 0;
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Zero(), P_inv_ = Eigen::Matrix3d::Zero(), U_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d half_size_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> normals_;
  std::vector<double> offsets_;
  std::vector<Eigen::Vector3d> vertices_;
  double bounding_radius_ = 0;
  double inscribed_radius_ = 0;
};

}  // namespace tvcbf
