#include "tvcbf/geometry/shape.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {
namespace {

void RequirePositive(std::string_view shape, std::string_view field, double v) {
  TVCBF_THROW_UNLESS(std::isfinite(v) && v > 0, std::string(shape) + "." + std::string(field),
                     "must be finite and > 0, got " + FormatNumber(v));
}

double SafeSign(double v) { return v >= 0 ? 1.0 : -1.0; }

}  // namespace

std::string_view ShapeTypeName(ShapeType type) { return EnumName(type); }

std::span<const std::string_view> ShapeParameterNames(ShapeType type) {
  static constexpr std::array<std::string_view, 1> kRadius = {"radius"};
  static constexpr std::array<std::string_view, 2> kRadiusLength = {"radius", "length"};
  static constexpr std::array<std::string_view, 2> kCone = {"height", "half_angle"};
  static constexpr std::array<std::string_view, 1> kEllipsoid = {"semi_axes"};
  static constexpr std::array<std::string_view, 1> kBox = {"size"};
  static constexpr std::array<std::string_view, 2> kPolytope = {"A", "b"};
  static constexpr std::array<std::string_view, 3> kPaddedPolygon = {"C", "d", "radius"};
  switch (type) {
    case ShapeType::kSphere: return kRadius;
    case ShapeType::kCapsule:
    case ShapeType::kCylinder: return kRadiusLength;
    case ShapeType::kCone: return kCone;
    case ShapeType::kEllipsoid: return kEllipsoid;
    case ShapeType::kBox: return kBox;
    case ShapeType::kPolytope: return kPolytope;
    case ShapeType::kPaddedPolygon: return kPaddedPolygon;
  }
  return {};
}

Shape Shape::Sphere(double radius) {
  RequirePositive("sphere", "radius", radius);
  Shape s(ShapeType::kSphere);
  s.radius_ = radius;
  s.bounding_radius_ = radius;
  s.inscribed_radius_ = radius;
  return s;
}

Shape Shape::Capsule(double radius, double length) {
  RequirePositive("capsule", "radius", radius);
  RequirePositive("capsule", "length", length);
  Shape s(ShapeType::kCapsule);
  s.radius_ = radius;
  s.length_ = length;
  s.bounding_radius_ = 0.5 * length + radius;
  s.inscribed_radius_ = radius;
  return s;
}

Shape Shape::Cylinder(double radius, double length) {
  RequirePositive("cylinder", "radius", radius);
  RequirePositive("cylinder", "length", length);
  Shape s(ShapeType::kCylinder);
  s.radius_ = radius;
  s.length_ = length;
  s.bounding_radius_ = std::hypot(0.5 * length, radius);
  s.inscribed_radius_ = std::min(radius, 0.5 * length);
  return s;
}

Shape Shape::Cone(double height, double half_angle) {
  RequirePositive("cone", "height", height);
  if (!std::isfinite(half_angle) || !(half_angle > 0) || !(half_angle < 0.5 * std::numbers::pi)) {
    ThrowInputError("cone.half_angle", "must be in (0, pi/2) rad, got " + FormatNumber(half_angle));
  }
  Shape s(ShapeType::kCone);
  s.height_ = height;
  s.half_angle_ = half_angle;
  s.tan_half_angle_ = std::tan(half_angle);
  s.radius_ = height * s.tan_half_angle_;  // base radius
  s.bounding_radius_ = std::max(0.75 * height, std::hypot(0.25 * height, s.radius_));
  // Base plane at h/4; the lateral surface's line through the apex (3h/4
  // away, at half_angle to the axis) is 3h/4 sin(half_angle) away, and the
  // foot of that perpendicular lies on the slant segment.
  s.inscribed_radius_ = std::min(0.25 * height, 0.75 * height * std::sin(half_angle));
  return s;
}

Shape Shape::Ellipsoid(const Eigen::Vector3d& semi_axes) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(semi_axes[i]) || !(semi_axes[i] > 0)) {
      ThrowInputError("ellipsoid.semi_axes[" + std::to_string(i) + "]", "must be finite and > 0, got " + FormatNumber(semi_axes[i]));
    }
  }
  return EllipsoidFromMatrix(semi_axes.cwiseInverse().cwiseAbs2().asDiagonal());
}

Shape Shape::EllipsoidFromMatrix(const Eigen::Matrix3d& P) {
  if (!P.allFinite()) ThrowInputError("ellipsoid.P", "must be finite");
  const double scale = P.cwiseAbs().maxCoeff();
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) ThrowInputError("ellipsoid.P", "must be symmetric");
  const Eigen::Matrix3d Ps = 0.5 * (P + P.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Ps);
  const double lmin = eig.eigenvalues().minCoeff();
  const double lmax = eig.eigenvalues().maxCoeff();
  if (!(lmin > 1e-12 * lmax) || !(lmin > 0)) {
    ThrowInputError("ellipsoid.P", "must be positive definite, smallest eigenvalue got " + FormatNumber(lmin));
  }
  Shape s(ShapeType::kEllipsoid);
  s.P_ = Ps;
  s.P_inv_ = Ps.inverse();
  s.P_inv_ = 0.5 * (s.P_inv_ + s.P_inv_.transpose()).eval();
  Eigen::LLT<Eigen::Matrix3d> llt(Ps);
  s.U_ = llt.matrixU();
  s.bounding_radius_ = 1.0 / std::sqrt(lmin);
  s.inscribed_radius_ = 1.0 / std::sqrt(lmax);
  return s;
}

Shape Shape::Box(const Eigen::Vector3d& size) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(size[i]) || !(size[i] > 0)) {
      ThrowInputError("box.size[" + std::to_string(i) + "]", "must be finite and > 0, got " + FormatNumber(size[i]));
    }
  }
  Shape s(ShapeType::kBox);
  s.half_size_ = 0.5 * size;
  for (int i = 0; i < 3; ++i) {
    for (double sign : {1.0, -1.0}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[i] = sign;
      s.normals_.push_back(n);
      s.offsets_.push_back(s.half_size_[i]);
    }
  }
  for (int k = 0; k < 8; ++k) {
    s.vertices_.emplace_back((k & 1 ? 1 : -1) * s.half_size_.x(), (k & 2 ? 1 : -1) * s.half_size_.y(),
                             (k & 4 ? 1 : -1) * s.half_size_.z());
  }
  s.bounding_radius_ = s.half_size_.norm();
  s.inscribed_radius_ = s.half_size_.minCoeff();
  return s;
}

Shape Shape::Polytope(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  if (A.cols() != 3) ThrowInputError("polytope.A", "rows must have 3 entries, got " + std::to_string(A.cols()));
  if (A.rows() != b.size()) {
    ThrowInputError("polytope.b", "must have one entry per row of A (" + std::to_string(A.rows()) + "), got " +
                              std::to_string(b.size()));
  }
  if (A.rows() < 4 || A.rows() > kMaxHalfspaces) {
    ThrowInputError("polytope.A", "must have between 4 and " + std::to_string(kMaxHalfspaces) + " rows, got " +
                              std::to_string(A.rows()));
  }
  Shape s(ShapeType::kPolytope);
  for (int i = 0; i < A.rows(); ++i) {
    const std::string row = "A[" + std::to_string(i) + "]";
    if (!A.row(i).allFinite()) ThrowInputError("polytope." + row, "must be finite");
    if (!(A.row(i).norm() > 0)) ThrowInputError("polytope." + row, "must be non-zero");
    if (!std::isfinite(b[i]) || !(b[i] > 0)) {
      ThrowInputError("polytope.b[" + std::to_string(i) + "]",
           "must be finite and > 0 (the origin must be strictly inside), got " + FormatNumber(b[i]));
    }
    // Rows are normalised: a^T x <= b and (a/|a|)^T x <= b/|a| are the same set.
    const double na = A.row(i).norm();
    s.normals_.push_back(A.row(i).transpose() / na);
    s.offsets_.push_back(b[i] / na);
  }
  s.FinishPolytope();
  return s;
}

void Shape::FinishPolytope() {
  const int m = num_halfspaces();
  // Bounded <=> the recession cone {d : A d <= 0} is {0}: A has rank 3 and no
  // candidate extreme ray +-(a_i x a_j) lies in the cone.
  Eigen::MatrixXd A(m, 3);
  for (int i = 0; i < m; ++i) A.row(i) = normals_[i].transpose();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
  lu.setThreshold(1e-9);
  if (lu.rank() < 3) ThrowInputError("polytope.A", "must describe a bounded set (its rows span fewer than 3 dimensions)");
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      Eigen::Vector3d d = normals_[i].cross(normals_[j]);
      if (d.norm() < 1e-9) continue;
      d.normalize();
      for (double sign : {1.0, -1.0}) {
        if ((A * (sign * d)).maxCoeff() <= 1e-9) {
          ThrowInputError("polytope.A", "must describe a bounded set (unbounded along " + FormatVector(sign * d) + ")");
        }
      }
    }
  }
  // Vertex enumeration (setup only): intersections of three planes that
  // satisfy every inequality.
  double scale = 0;
  for (double bi : offsets_) scale = std::max(scale, bi);
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      for (int k = j + 1; k < m; ++k) {
        Eigen::Matrix3d M;
        M << normals_[i].transpose(), normals_[j].transpose(), normals_[k].transpose();
        if (std::abs(M.determinant()) < 1e-10) continue;
        const Eigen::Vector3d v = M.partialPivLu().solve(Eigen::Vector3d(offsets_[i], offsets_[j], offsets_[k]));
        bool inside = true;
        for (int l = 0; l < m && inside; ++l) inside = normals_[l].dot(v) <= offsets_[l] + 1e-9 * scale;
        if (!inside) continue;
        bool dup = false;
        for (const auto& w : vertices_) dup = dup || (w - v).norm() < 1e-9 * scale;
        if (!dup) vertices_.push_back(v);
      }
    }
  }
  bounding_radius_ = 0;
  for (const auto& v : vertices_) bounding_radius_ = std::max(bounding_radius_, v.norm());
  // The ball of radius rho is inside iff rho <= b_i for every (unit-normal) half-space.
  inscribed_radius_ = *std::min_element(offsets_.begin(), offsets_.end());
  // Offsets near the largest double overflow the vertex computation (no
  // vertex, or an infinite one); Support() needs the vertices.
  if (vertices_.size() < 4 || !std::isfinite(bounding_radius_)) {
    ThrowInputError("polytope.b", "must give at least 4 finite vertices (offsets too large?), got " +
                                      std::to_string(vertices_.size()) + " with bounding radius " +
                                      FormatNumber(bounding_radius_));
  }
}

Shape Shape::PaddedPolygon(const Eigen::MatrixXd& C, const Eigen::VectorXd& d, double radius) {
  if (C.cols() != 2) ThrowInputError("padded_polygon.C", "rows must have 2 entries, got " + std::to_string(C.cols()));
  if (C.rows() != d.size()) {
    ThrowInputError("padded_polygon.d", "must have one entry per row of C (" + std::to_string(C.rows()) + "), got " +
                                    std::to_string(d.size()));
  }
  if (C.rows() < 3 || C.rows() > kMaxHalfspaces) {
    ThrowInputError("padded_polygon.C", "must have between 3 and " + std::to_string(kMaxHalfspaces) + " rows, got " +
                                    std::to_string(C.rows()));
  }
  RequirePositive("padded_polygon", "radius", radius);
  Shape s(ShapeType::kPaddedPolygon);
  s.radius_ = radius;
  for (int i = 0; i < C.rows(); ++i) {
    const std::string row = "C[" + std::to_string(i) + "]";
    if (!C.row(i).allFinite()) ThrowInputError("padded_polygon." + row, "must be finite");
    if (!(C.row(i).norm() > 0)) ThrowInputError("padded_polygon." + row, "must be non-zero");
    if (!std::isfinite(d[i]) || !(d[i] > 0)) {
      ThrowInputError("padded_polygon.d[" + std::to_string(i) + "]",
           "must be finite and > 0 (the origin must be strictly inside), got " + FormatNumber(d[i]));
    }
    const double nc = C.row(i).norm();
    s.normals_.emplace_back(C(i, 0) / nc, C(i, 1) / nc, 0.0);
    s.offsets_.push_back(d[i] / nc);
  }
  s.FinishPolygon();
  return s;
}

void Shape::FinishPolygon() {
  const int m = num_halfspaces();
  // Bounded in the plane <=> no direction +-perp(c_i) has C d <= 0, and rank 2.
  bool spans = false;
  for (int i = 0; i < m && !spans; ++i) {
    for (int j = i + 1; j < m && !spans; ++j) {
      spans = std::abs(normals_[i].x() * normals_[j].y() - normals_[i].y() * normals_[j].x()) > 1e-9;
    }
  }
  if (!spans) ThrowInputError("padded_polygon.C", "must describe a bounded polygon (its rows are all parallel)");
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d perp(-normals_[i].y(), normals_[i].x());
    for (double sign : {1.0, -1.0}) {
      double worst = -1e300;
      for (int l = 0; l < m; ++l) worst = std::max(worst, sign * (normals_[l].head<2>().dot(perp)));
      if (worst <= 1e-9) {
        ThrowInputError("padded_polygon.C",
                        "must describe a bounded polygon (unbounded along " + FormatVector(sign * perp) + ")");
      }
    }
  }
  double scale = 0;
  for (double di : offsets_) scale = std::max(scale, di);
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      Eigen::Matrix2d M;
      M << normals_[i].head<2>().transpose(), normals_[j].head<2>().transpose();
      if (std::abs(M.determinant()) < 1e-10) continue;
      const Eigen::Vector2d v = M.inverse() * Eigen::Vector2d(offsets_[i], offsets_[j]);
      bool inside = true;
      for (int l = 0; l < m && inside; ++l) inside = normals_[l].head<2>().dot(v) <= offsets_[l] + 1e-9 * scale;
      if (!inside) continue;
      bool dup = false;
      for (const auto& w : vertices_) dup = dup || (w.head<2>() - v).norm() < 1e-9 * scale;
      if (!dup) vertices_.emplace_back(v.x(), v.y(), 0.0);
    }
  }
  std::sort(vertices_.begin(), vertices_.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x());
  });
  bounding_radius_ = 0;
  for (const auto& v : vertices_) bounding_radius_ = std::max(bounding_radius_, v.norm());
  bounding_radius_ += radius_;
  // Support function h(u) = h_polygon(u) + r >= r, with equality for u normal to the plane.
  inscribed_radius_ = radius_;
  if (vertices_.size() < 3 || !std::isfinite(bounding_radius_)) {  // as for polytopes
    ThrowInputError("padded_polygon.d", "must give at least 3 finite vertices (offsets or radius too large?), got " +
                                            std::to_string(vertices_.size()) + " with bounding radius " +
                                            FormatNumber(bounding_radius_));
  }
}

Eigen::Vector3d Shape::Support(const Eigen::Vector3d& n) const {
  switch (type_) {
    case ShapeType::kSphere: {
      const double nn = n.norm();
      return nn > 0 ? Eigen::Vector3d(radius_ / nn * n) : Eigen::Vector3d(radius_, 0, 0);
    }
    case ShapeType::kCapsule: {
      const double nn = n.norm();
      Eigen::Vector3d p(SafeSign(n.x()) * 0.5 * length_, 0, 0);
      if (nn > 0) p += (radius_ / nn) * n;
      return p;
    }
    case ShapeType::kCylinder: {
      const double r = std::hypot(n.y(), n.z());
      Eigen::Vector3d p(SafeSign(n.x()) * 0.5 * length_, 0, 0);
      if (r > 0) {
        p.y() = radius_ * n.y() / r;
        p.z() = radius_ * n.z() / r;
      }
      return p;
    }
    case ShapeType::kCone: {
      const double r = std::hypot(n.y(), n.z());
      const double apex = -0.75 * height_ * n.x();
      const double rim = 0.25 * height_ * n.x() + radius_ * r;
      if (apex > rim) return Eigen::Vector3d(-0.75 * height_, 0, 0);
      Eigen::Vector3d p(0.25 * height_, 0, 0);
      if (r > 0) {
        p.y() = radius_ * n.y() / r;
        p.z() = radius_ * n.z() / r;
      }
      return p;
    }
    case ShapeType::kEllipsoid: {
      const Eigen::Vector3d w = P_inv_ * n;
      const double q = n.dot(w);
      return q > 0 ? Eigen::Vector3d(w / std::sqrt(q)) : Eigen::Vector3d(1.0 / std::sqrt(P_(0, 0)), 0, 0);
    }
    case ShapeType::kBox:
      return Eigen::Vector3d(SafeSign(n.x()) * half_size_.x(), SafeSign(n.y()) * half_size_.y(),
                             SafeSign(n.z()) * half_size_.z());
    case ShapeType::kPolytope:
    case ShapeType::kPaddedPolygon: {
      int best = 0;
      double best_v = -1e300;
      for (int i = 0; i < static_cast<int>(vertices_.size()); ++i) {
        const double v = n.dot(vertices_[i]);
        if (v > best_v) {
          best_v = v;
          best = i;
        }
      }
      Eigen::Vector3d p = vertices_[best];
      if (type_ == ShapeType::kPaddedPolygon) {
        const double nn = n.norm();
        if (nn > 0) p += (radius_ / nn) * n;
      }
      return p;
    }
  }
  return Eigen::Vector3d::Zero();
}

namespace {
// Distance from q to the polygon alpha * conv(vertices) in the plane.
double PolygonDistance(const std::vector<Eigen::Vector3d>& verts, const std::vector<Eigen::Vector3d>& normals,
                       const std::vector<double>& offsets, double alpha, const Eigen::Vector2d& q) {
  bool inside = true;
  for (size_t i = 0; i < normals.size() && inside; ++i) inside = normals[i].head<2>().dot(q) <= alpha * offsets[i];
  if (inside) return 0;
  double best = 1e300;
  const size_t n = verts.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = alpha * verts[i].head<2>();
    const Eigen::Vector2d b = alpha * verts[(i + 1) % n].head<2>();
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    best = std::min(best, (a + t * ab - q).norm());
  }
  return best;
}
}  // namespace

double Shape::Gauge(const Eigen::Vector3d& x) const {
  switch (type_) {
    case ShapeType::kSphere: return x.norm() / radius_;
    case ShapeType::kEllipsoid: return (U_ * x).norm();
    case ShapeType::kBox: return x.cwiseAbs().cwiseQuotient(half_size_).maxCoeff();
    case ShapeType::kCylinder:
      return std::max(std::abs(x.x()) / (0.5 * length_), std::hypot(x.y(), x.z()) / radius_);
    case ShapeType::kCone: {
      const double r = std::hypot(x.y(), x.z());
      return std::max({0.0, x.x() / (0.25 * height_), (r / tan_half_angle_ - x.x()) / (0.75 * height_)});
    }
    case ShapeType::kCapsule: {
      const double a = std::abs(x.x()), rho = std::hypot(x.y(), x.z()), l = 0.5 * length_;
      const double a1 = rho / radius_;
      if (a <= a1 * l) return a1;
      // Gauge attained on an end cap: (a - alpha l)^2 + rho^2 = (alpha R)^2, smaller root.
      const double disc = std::max(0.0, a * a * radius_ * radius_ - rho * rho * (l * l - radius_ * radius_));
      return (a * a + rho * rho) / (a * l + std::sqrt(disc));
    }
    case ShapeType::kPolytope: {
      double g = 0;
      for (size_t i = 0; i < offsets_.size(); ++i) g = std::max(g, normals_[i].dot(x) / offsets_[i]);
      return g;
    }
    case ShapeType::kPaddedPolygon: {
      // f(alpha) = dist(x, alpha * polygon) - alpha * R is decreasing; bisection.
      const auto f = [&](double alpha) {
        const double dp = PolygonDistance(vertices_, normals_, offsets_, alpha, x.head<2>());
        return std::hypot(dp, x.z()) - alpha * radius_;
      };
      double lo = 0, hi = std::max(1e-300, x.norm() / radius_);  // f(hi) <= 0 since 0 is in the polygon
      if (f(lo) <= 0) return 0;
      for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) > 0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
  }
  return 0;
}

}  // namespace tvcbf
