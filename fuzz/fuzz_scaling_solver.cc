// libFuzzer target: the scaling solver on arbitrary shapes and poses (issue 7).
//
// The bytes are decoded (FuzzedDataProvider) into two shapes of any type,
// built through the public factories (Shape::Sphere, ..., Shape::Polytope,
// Shape::PaddedPolygon) with arbitrary parameters -- ordinary, degenerate,
// huge, tiny, negative, infinite, NaN; std::invalid_argument for a rejected
// parameter ends the input -- two poses (position + quaternion, normalised
// when non-zero; positions may be non-finite), two scale factors (mostly 1)
// and solver settings, then ComputeScaling with gradients.
//
// Oracle (the contract of src/tvcbf/collision/scaling.h): when the result is
// ok (kSolved), alpha is finite and > 0 and the witness point, the normal and
// both gradients are finite. The one documented exception is coincident
// origins, where alpha* = 0 with zero gradients. A non-ok status is fine.
// ComputeScaling must not throw. A breach aborts via __builtin_trap().
//
// Work per input is bounded: at most 2 shapes of at most kMaxHalfspaces + 1
// rows (the library rejects more), at most 100 solver iterations.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <fuzzer/FuzzedDataProvider.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"

namespace {

using tvcbf::Pose;
using tvcbf::Shape;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSpecial[] = {
    0.0,    -0.0,  1.0,   -1.0,  0.5,   2.0,   1e-15, 1e-12, 1e-9, 1e-6, 1e6,
    1e9,    1e12,  1e15,  1e-300, 1e300, std::numeric_limits<double>::min(),
    std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
    std::numeric_limits<double>::lowest(), std::numeric_limits<double>::epsilon(), kInf, -kInf,
    std::numeric_limits<double>::quiet_NaN(), std::numbers::pi / 2, std::numbers::pi / 2 - 1e-15, 1e-7};

// A double: ordinary values, values of any magnitude, special values, raw bits.
double Number(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 4)) {
    case 0: return in.ConsumeFloatingPointInRange<double>(-4.0, 4.0);
    case 1: {
      const double m = in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
      const int e = in.ConsumeIntegralInRange<int>(-330, 308);
      return m * std::pow(10.0, e);
    }
    case 2: return kSpecial[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kSpecial) - 1)];
    case 3: return in.ConsumeFloatingPoint<double>();
    default: {
      std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
      double v;
      static_assert(sizeof v == sizeof bits);
      __builtin_memcpy(&v, &bits, sizeof v);
      return v;
    }
  }
}

// A shape parameter: usually positive (so that construction succeeds and the
// solver runs), sometimes anything.
double Parameter(FuzzedDataProvider& in) {
  const bool any = in.ConsumeIntegralInRange<int>(0, 7) == 7;
  const double v = Number(in);
  return any ? v : std::abs(v);
}

Eigen::Vector3d Vector3(FuzzedDataProvider& in, double (*f)(FuzzedDataProvider&)) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = f(in);
  return v;
}

// A direction in the plane (2) or space (3): from a table of well-spread
// directions, from angles, or raw numbers; then an arbitrary length.
Eigen::Vector3d Direction(FuzzedDataProvider& in, int dim) {
  static const Eigen::Vector3d kTable[] = {{1, 0, 0},  {-1, 0, 0},  {0, 1, 0},   {0, -1, 0},  {0, 0, 1},
                                           {0, 0, -1}, {1, 1, 1},   {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1},
                                           {1, 1, 0},  {-1, 1, 0},  {1, -1, 0},  {-1, -1, 0}};
  Eigen::Vector3d d;
  switch (in.ConsumeIntegralInRange<int>(0, 2)) {
    case 0: {
      d = kTable[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kTable) - 1)];
      if (in.ConsumeBool()) d += Vector3(in, Number) * 1e-3;  // a perturbation of any size
      break;
    }
    case 1: {
      const double theta = in.ConsumeFloatingPointInRange<double>(-std::numbers::pi, std::numbers::pi);
      const double phi = in.ConsumeFloatingPointInRange<double>(-std::numbers::pi / 2, std::numbers::pi / 2);
      d = dim == 2 ? Eigen::Vector3d(std::cos(theta), std::sin(theta), 0)
                   : Eigen::Vector3d(std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), std::sin(phi));
      break;
    }
    default: d = Vector3(in, Number);
  }
  if (in.ConsumeBool()) d *= Parameter(in);
  return d;
}

// Rows of a halfspace description (A x <= b or C y <= d): `dim` columns as a
// rule, sometimes a wrong number; the row count is small as a rule.
void Halfspaces(FuzzedDataProvider& in, int dim, int min_rows, Eigen::MatrixXd& A, Eigen::VectorXd& b) {
  const int rows = in.ConsumeBool() ? in.ConsumeIntegralInRange<int>(min_rows, min_rows + 6)
                                    : in.ConsumeIntegralInRange<int>(0, tvcbf::kMaxHalfspaces + 1);
  const int cols = in.ConsumeIntegralInRange<int>(0, 31) == 31 ? (in.ConsumeBool() ? dim - 1 : dim + 1) : dim;
  const int b_size = in.ConsumeIntegralInRange<int>(0, 31) == 31 ? in.ConsumeIntegralInRange<int>(0, rows + 1) : rows;
  A.setZero(rows, cols);
  b.setZero(b_size);
  // Random rows rarely bound a set; as a rule the first rows are a simplex
  // (bounded), possibly perturbed, and the others arbitrary.
  static const Eigen::Vector3d kSimplex3[] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  static const Eigen::Vector3d kSimplex2[] = {{1, 0, 0}, {-1, 1, 0}, {-1, -1, 0}};
  const bool simplex = in.ConsumeIntegralInRange<int>(0, 3) != 0;
  for (int i = 0; i < rows; ++i) {
    Eigen::Vector3d d;
    if (simplex && i < min_rows) {
      d = dim == 3 ? kSimplex3[i] : kSimplex2[i];
      if (in.ConsumeBool()) d += 0.5 * Direction(in, dim);
    } else {
      d = Direction(in, dim);
    }
    for (int j = 0; j < std::min(cols, 3); ++j) A(i, j) = d[j];
    if (i < b_size) b[i] = Parameter(in);
  }
}

Eigen::Matrix3d EllipsoidMatrix(FuzzedDataProvider& in) {
  Eigen::Matrix3d P;
  if (in.ConsumeBool()) {  // R diag(1/a^2) R^T: symmetric, usually positive definite
    const Eigen::Vector3d axes = Vector3(in, Parameter);
    Eigen::Vector4d q;
    for (int i = 0; i < 4; ++i) q[i] = in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
    const Eigen::Matrix3d R =
        q.norm() > 1e-6 ? Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix()
                        : Eigen::Matrix3d::Identity();
    P = R * axes.cwiseInverse().cwiseAbs2().asDiagonal() * R.transpose();
  } else {  // anything
    for (int i = 0; i < 9; ++i) P(i / 3, i % 3) = Number(in);
  }
  return P;
}

std::optional<Shape> MakeShape(FuzzedDataProvider& in) {
  try {
    switch (in.ConsumeIntegralInRange<int>(0, 8)) {
      case 0: return Shape::Sphere(Parameter(in));
      case 1: {
        const double r = Parameter(in);
        return Shape::Capsule(r, Parameter(in));
      }
      case 2: {
        const double r = Parameter(in);
        return Shape::Cylinder(r, Parameter(in));
      }
      case 3: {
        const double h = Parameter(in);
        const double a = in.ConsumeBool() ? in.ConsumeFloatingPointInRange<double>(0, std::numbers::pi / 2) : Number(in);
        return Shape::Cone(h, a);
      }
      case 4: return Shape::Ellipsoid(Vector3(in, Parameter));
      case 5: return Shape::EllipsoidFromMatrix(EllipsoidMatrix(in));
      case 6: return Shape::Box(Vector3(in, Parameter));
      case 7: {
        Eigen::MatrixXd A;
        Eigen::VectorXd b;
        Halfspaces(in, 3, 4, A, b);
        return Shape::Polytope(A, b);
      }
      default: {
        Eigen::MatrixXd C;
        Eigen::VectorXd d;
        Halfspaces(in, 2, 3, C, d);
        return Shape::PaddedPolygon(C, d, Parameter(in));
      }
    }
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // a rejected parameter: the documented behaviour
  }
}

Pose MakePose(FuzzedDataProvider& in) {
  Eigen::Vector3d p;
  if (in.ConsumeBool()) {
    for (int i = 0; i < 3; ++i) p[i] = in.ConsumeFloatingPointInRange<double>(-5.0, 5.0);
  } else {
    p = Vector3(in, Number);  // may be huge or non-finite (kInvalidInput)
  }
  Eigen::Vector4d q(1, 0, 0, 0);
  switch (in.ConsumeIntegralInRange<int>(0, 2)) {
    case 0: break;  // identity
    case 1:
      for (int i = 0; i < 4; ++i) q[i] = in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
      break;
    default:
      for (int i = 0; i < 4; ++i) q[i] = Number(in);
  }
  // Normalised when non-zero (Pose::FromPositionQuaternion); a zero or
  // non-finite quaternion leaves the identity.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  try {
    R = Pose::FromPositionQuaternion(Eigen::Vector3d::Zero(), q).rotation();
  } catch (const std::invalid_argument&) {
  }
  return Pose(p, R);
}

template <typename Derived>
bool Finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

void PrintShape(const char* name, const Shape& s, const Pose& X, double scale) {
  std::fprintf(stderr, "  %s: %s radius %.17g length %.17g height %.17g half_angle %.17g halfspaces %d bounding %.17g scale %.17g\n",
               name, std::string(s.type_name()).c_str(), s.radius(), s.length(), s.height(), s.half_angle(),
               s.num_halfspaces(), s.bounding_radius(), scale);
  for (int i = 0; i < s.num_halfspaces(); ++i) {
    std::fprintf(stderr, "     n [%.17g %.17g %.17g] <= %.17g\n", s.normals()[i].x(), s.normals()[i].y(), s.normals()[i].z(),
                 s.offsets()[i]);
  }
  if (s.type() == tvcbf::ShapeType::kEllipsoid || s.type() == tvcbf::ShapeType::kBox) {
    const Eigen::Matrix3d& P = s.P();
    std::fprintf(stderr, "     P [%.17g %.17g %.17g; %.17g %.17g %.17g; %.17g %.17g %.17g] half_size [%.17g %.17g %.17g]\n",
                 P(0, 0), P(0, 1), P(0, 2), P(1, 0), P(1, 1), P(1, 2), P(2, 0), P(2, 1), P(2, 2), s.half_size().x(),
                 s.half_size().y(), s.half_size().z());
  }
  const Eigen::Matrix3d& R = X.rotation();
  std::fprintf(stderr, "     at [%.17g %.17g %.17g] R [%.17g %.17g %.17g; %.17g %.17g %.17g; %.17g %.17g %.17g]\n", X.translation().x(),
               X.translation().y(), X.translation().z(), R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}

struct Case {
  const Shape& A;
  const Pose& X_WA;
  double scale_A;
  const Shape& B;
  const Pose& X_WB;
  double scale_B;
  const tvcbf::ScalingSettings& settings;
};

void PrintCase(const char* what, const Case& c) {
  std::fprintf(stderr, "fuzz_scaling_solver: %s\n  settings: method %s fallback %d tolerance %g max_iterations %d\n", what,
               std::string(tvcbf::ScalingMethodName(c.settings.method)).c_str(), c.settings.fallback_to_interior_point,
               c.settings.tolerance, c.settings.max_iterations);
  PrintShape("A", c.A, c.X_WA, c.scale_A);
  PrintShape("B", c.B, c.X_WB, c.scale_B);
}

[[noreturn]] void Finding(const char* what, const Case& c, const tvcbf::ScalingResult& r) {
  PrintCase(what, c);
  std::fprintf(stderr,
               "  result: status %s alpha %.17g iterations %d\n  p_W [%.17g %.17g %.17g] n_W [%.17g %.17g %.17g]\n"
               "  grad_A [%g %g %g %g %g %g]\n  grad_B [%g %g %g %g %g %g]\n",
               std::string(tvcbf::ScalingStatusName(r.status)).c_str(), r.alpha, r.iterations, r.p_W.x(), r.p_W.y(),
               r.p_W.z(), r.n_W.x(), r.n_W.y(), r.n_W.z(), r.grad_A[0], r.grad_A[1], r.grad_A[2], r.grad_A[3],
               r.grad_A[4], r.grad_A[5], r.grad_B[0], r.grad_B[1], r.grad_B[2], r.grad_B[3], r.grad_B[4], r.grad_B[5]);
  __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  tvcbf::ScalingSettings settings;
  settings.method = in.ConsumeBool() ? tvcbf::ScalingMethod::kInteriorPoint : tvcbf::ScalingMethod::kSupportRaycast;
  settings.fallback_to_interior_point = !in.ConsumeBool();
  static constexpr double kTolerances[] = {1e-12, 1e-9, 1e-6, 1e-3, 1e-15, 1e-1};
  settings.tolerance = kTolerances[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kTolerances) - 1)];
  settings.max_iterations = in.ConsumeBool() ? in.ConsumeIntegralInRange<int>(1, 100) : 60;
  settings.compute_gradients = true;
  const double scale_A = in.ConsumeIntegralInRange<int>(0, 7) == 7 ? Number(in) : 1.0;
  const double scale_B = in.ConsumeIntegralInRange<int>(0, 7) == 7 ? Number(in) : 1.0;

  const std::optional<Shape> A = MakeShape(in);
  if (!A) return 0;
  const std::optional<Shape> B = MakeShape(in);
  if (!B) return 0;
  const Pose X_WA = MakePose(in);
  const Pose X_WB = MakePose(in);

  const Case c{*A, X_WA, scale_A, *B, X_WB, scale_B, settings};
  static const bool print = std::getenv("TVCBF_FUZZ_PRINT") != nullptr;  // to inspect a reproducer
  if (print) PrintCase("input", c);
  tvcbf::ScalingResult r;
  try {
    r = tvcbf::ComputeScaling(*A, X_WA, scale_A, *B, X_WB, scale_B, settings);
  } catch (...) {
    Finding("ComputeScaling threw (documented never to throw)", c, r);
  }
  if (print) std::fprintf(stderr, "  status %s alpha %.17g\n", std::string(tvcbf::ScalingStatusName(r.status)).c_str(), r.alpha);
  if (!r.ok()) return 0;
  if (!std::isfinite(r.alpha) || !(r.alpha >= 0)) Finding("solved with a non-finite or negative alpha", c, r);
  if (!Finite(r.p_W) || !Finite(r.n_W)) Finding("solved with a non-finite point or normal", c, r);
  if (!Finite(r.grad_A) || !Finite(r.grad_B)) Finding("solved with non-finite gradients", c, r);
  if (r.alpha == 0) {
    // Only at coincident origins (scaling.h; ComputeScaling's test is
    // |r_B - r_A| <= 1e-15 max(s_A rho_A, s_B rho_B), rho the bounding radii),
    // with zero gradients.
    const double scale = std::max(scale_A * A->bounding_radius(), scale_B * B->bounding_radius());
    const bool coincident = (X_WB.translation() - X_WA.translation()).norm() <= 1e-15 * scale;
    if (!coincident) Finding("solved with alpha = 0 at distinct origins", c, r);
    if (!r.grad_A.isZero(0) || !r.grad_B.isZero(0)) Finding("non-zero gradients at coincident origins", c, r);
  }
  return 0;
}
