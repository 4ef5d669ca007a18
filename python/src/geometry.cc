// Pose, Shape and compute_scaling (tvcbf/geometry/*.h, tvcbf/collision/scaling.h).

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "common.h"
#include "tvcbf/fcl/distance.h"

namespace tvcbf::python {
namespace {

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

std::string FmtVec(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Fmt(v[i]);
  return s + "]";
}

/// Unit quaternion [w, x, y, z] of a rotation matrix, w >= 0.
Eigen::Vector4d QuaternionOf(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  if (wxyz[0] < 0) wxyz = -wxyz;
  return wxyz;
}

/// k x 3 array of a list of 3-vectors.
Eigen::MatrixXd Rows(const std::vector<Eigen::Vector3d>& v) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) M.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return M;
}

std::string ShapeRepr(const Shape& s) {
  const std::string t(s.type_name());
  switch (s.type()) {
    case ShapeType::kSphere:
      return "Shape.sphere(radius=" + Fmt(s.radius()) + ")";
    case ShapeType::kCapsule:
    case ShapeType::kCylinder:
      return "Shape." + t + "(radius=" + Fmt(s.radius()) + ", length=" + Fmt(s.length()) + ")";
    case ShapeType::kCone:
      return "Shape.cone(height=" + Fmt(s.height()) + ", half_angle=" + Fmt(s.half_angle()) + ")";
    case ShapeType::kBox:
      return "Shape.box(size=" + FmtVec(2.0 * s.half_size()) + ")";
    case ShapeType::kEllipsoid:
      return "<Shape ellipsoid, bounding_radius=" + Fmt(s.bounding_radius()) + ">";
    case ShapeType::kPolytope:
    case ShapeType::kPaddedPolygon:
      return "<Shape " + t + " with " + std::to_string(s.num_halfspaces()) +
             " half-spaces, bounding_radius=" + Fmt(s.bounding_radius()) + ">";
  }
  return "<Shape>";
}

ScalingSettings MakeScalingSettings(double tolerance, int max_iterations, const std::string& method,
                                    bool fallback_to_interior_point, bool compute_gradients, bool closed_form) {
  ScalingSettings s;
  s.closed_form = closed_form;
  s.tolerance = tolerance;
  s.max_iterations = max_iterations;
  s.method = ParseEnum(method, kScalingMethods, "scaling.method");
  s.fallback_to_interior_point = fallback_to_interior_point;
  s.compute_gradients = compute_gradients;
  return s;
}

}  // namespace

void BindGeometry(py::module_& m) {
  // ---------------------------------------------------------------- Pose
  py::class_<Pose> pose(m, "Pose", R"doc(
Rigid pose X_WB of a body B in the world W: a position p_WB (m) and a rotation
matrix R_WB. Pose derivatives are 6-vectors [d/dp, d/dtheta] with theta a
small rotation applied in the world frame, R <- exp([dtheta]x) R.

Array attributes return copies (numpy); assign the whole attribute to change it.
)doc");
  pose.def(py::init([](ArrayLike position, ArrayLike rotation) {
             Pose X;
             if (!position.is_none()) X.translation() = ToVec3(position, "Pose.position");
             if (!rotation.is_none()) X.rotation() = ToMat3(rotation, "Pose.rotation");
             return X;
           }),
           py::arg("position") = py::none(), py::arg("rotation") = py::none(),
           "Pose(position=[0, 0, 0], rotation=identity). The rotation is taken as given (not re-orthonormalised).");
  pose.def_property(
      "position", [](const Pose& X) -> Eigen::Vector3d { return X.translation(); },
      [](Pose& X, ArrayLike v) { X.translation() = ToVec3(v, "Pose.position"); },
      "Position p_WB (3,), metres, world frame.");
  pose.def_property(
      "rotation", [](const Pose& X) -> Eigen::Matrix3d { return X.rotation(); },
      [](Pose& X, ArrayLike v) { X.rotation() = ToMat3(v, "Pose.rotation"); }, "Rotation matrix R_WB (3, 3).");
  pose.def_property_readonly(
      "quaternion", [](const Pose& X) { return QuaternionOf(X.rotation()); },
      "The rotation as a unit quaternion [w, x, y, z] with w >= 0 (a copy).");
  pose.def_static(
      "from_position_quaternion",
      [](ArrayLike p, ArrayLike wxyz) {
        return Pose::FromPositionQuaternion(ToVec3(p, "position"), ToVec4(wxyz, "quaternion"));
      },
      py::arg("position"), py::arg("quaternion"),
      "Pose from a position (3,) and a quaternion [w, x, y, z] (normalised). A non-finite position or a zero or "
      "non-finite quaternion raises ValueError.");
  pose.def(
      "perturbed", [](const Pose& X, ArrayLike delta) { return X.Perturbed(ToVec6(delta, "delta")); }, py::arg("delta"),
      "The pose moved by the world-frame perturbation [dp; dtheta]: p + dp, exp([dtheta]x) R.");
  pose.def(
      "to_world", [](const Pose& X, ArrayLike p_B) -> Eigen::Vector3d { return X.ToWorld(ToVec3(p_B, "p_B")); },
      py::arg("p_B"), "The point of body coordinates p_B in world coordinates: p + R p_B.");
  pose.def(
      "matrix",
      [](const Pose& X) {
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        T.topLeftCorner<3, 3>() = X.rotation();
        T.topRightCorner<3, 1>() = X.translation();
        return T;
      },
      "The 4 x 4 homogeneous transform [[R, p], [0, 1]].");
  pose.def("__repr__", [](const Pose& X) {
    return "Pose.from_position_quaternion(" + FmtVec(X.translation()) + ", " + FmtVec(QuaternionOf(X.rotation())) + ")";
  });
  Copyable(pose);

  m.def(
      "exp_so3", [](ArrayLike w) -> Eigen::Matrix3d { return ExpSO3(ToVec3(w, "w")); }, py::arg("w"),
      "Rotation matrix exp([w]x) (Rodrigues) of a rotation vector w (3,).");

  // ---------------------------------------------------------------- Shape
  py::class_<Shape> shape(m, "Shape", R"doc(
A convex primitive in its body frame (DCOL conventions). Every shape contains
its body origin and scales uniformly about it. Build one with the static
factories: sphere, capsule, cylinder, cone, ellipsoid, ellipsoid_from_matrix,
box, polytope, padded_polygon. Bad parameters raise ValueError naming the
field, e.g. "sphere.radius must be finite and > 0, got -1".
)doc");
  shape.def_static("sphere", &Shape::Sphere, py::arg("radius"), "Sphere |x| <= radius.");
  shape.def_static("capsule", &Shape::Capsule, py::arg("radius"), py::arg("length"),
                   "Capsule: within radius of the segment [-length/2, length/2] on the body x axis.");
  shape.def_static("cylinder", &Shape::Cylinder, py::arg("radius"), py::arg("length"),
                   "Cylinder along body x: |x_x| <= length/2, |(x_y, x_z)| <= radius.");
  shape.def_static("cone", &Shape::Cone, py::arg("height"), py::arg("half_angle"),
                   "Cone along body x: apex at x = -3h/4, base disk at x = +h/4 (origin at the centroid); "
                   "half_angle in radians.");
  shape.def_static(
      "ellipsoid", [](ArrayLike semi_axes) { return Shape::Ellipsoid(ToVec3(semi_axes, "ellipsoid.semi_axes")); },
      py::arg("semi_axes"), "Axis-aligned ellipsoid with the given semi-axes (3,).");
  shape.def_static(
      "ellipsoid_from_matrix", [](ArrayLike P) { return Shape::EllipsoidFromMatrix(ToMat3(P, "ellipsoid.P")); },
      py::arg("P"), "Ellipsoid x^T P x <= 1, P (3, 3) symmetric positive definite.");
  shape.def_static(
      "box", [](ArrayLike size) { return Shape::Box(ToVec3(size, "box.size")); }, py::arg("size"),
      "Box |x_i| <= size_i / 2 (size: full edge lengths, (3,)).");
  shape.def_static(
      "polytope",
      [](ArrayLike A, ArrayLike b) { return Shape::Polytope(ToMatrix(A, "polytope.A"), ToVector(b, "polytope.b")); },
      py::arg("A"), py::arg("b"),
      "Polytope A x <= b: A (k, 3), b (k,), bounded, b > 0 (origin strictly inside), 4 <= k <= 32.");
  shape.def_static(
      "padded_polygon",
      [](ArrayLike C, ArrayLike d, double radius) {
        return Shape::PaddedPolygon(ToMatrix(C, "padded_polygon.C"), ToVector(d, "padded_polygon.d"), radius);
      },
      py::arg("C"), py::arg("d"), py::arg("radius"),
      "Padded polygon: within radius of {[y; 0] : C y <= d} (C (k, 2), d (k,) > 0, bounded).");
  shape.def_property_readonly(
      "type_name", [](const Shape& s) { return std::string(s.type_name()); },
      "\"sphere\", \"capsule\", \"cylinder\", \"cone\", \"ellipsoid\", \"box\", \"polytope\" or \"padded_polygon\".");
  shape.def(
      "support", [](const Shape& s, ArrayLike n) -> Eigen::Vector3d { return s.Support(ToVec3(n, "n")); }, py::arg("n"),
      "A point of the shape (body frame) maximising n . x (n need not be unit).");
  shape.def(
      "gauge", [](const Shape& s, ArrayLike x) { return s.Gauge(ToVec3(x, "x")); }, py::arg("x"),
      "Gauge (Minkowski functional): the least alpha >= 0 with x in alpha * shape (x in body coordinates).");
  shape.def_property_readonly("bounding_radius", &Shape::bounding_radius,
                              "Radius of the smallest origin-centred ball containing the shape.");
  shape.def_property_readonly("radius", &Shape::radius, "Sphere, capsule, cylinder, padded polygon: radius (else 0).");
  shape.def_property_readonly("length", &Shape::length, "Capsule, cylinder: length (else 0).");
  shape.def_property_readonly("height", &Shape::height, "Cone: height (else 0).");
  shape.def_property_readonly("half_angle", &Shape::half_angle, "Cone: half angle, rad (else 0).");
  shape.def_property_readonly(
      "P", [](const Shape& s) -> Eigen::Matrix3d { return s.P(); }, "Ellipsoid: P of x^T P x <= 1 (else zeros).");
  shape.def_property_readonly(
      "half_size", [](const Shape& s) -> Eigen::Vector3d { return s.half_size(); },
      "Box: half edge lengths (else zeros).");
  shape.def_property_readonly(
      "normals", [](const Shape& s) { return Rows(s.normals()); },
      "Polytope and box: rows of A (k, 3); padded polygon: rows of C padded with a zero third column.");
  shape.def_property_readonly(
      "offsets",
      [](const Shape& s) {
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(s.offsets().data(), s.num_halfspaces()));
      },
      "Polytope and box: entries of b; padded polygon: entries of d.");
  shape.def_property_readonly(
      "vertices", [](const Shape& s) { return Rows(s.vertices()); },
      "Polytope and box: vertices (v, 3); padded polygon: polygon vertices [y, 0], counter-clockwise.");
  shape.def_property_readonly("num_halfspaces", &Shape::num_halfspaces,
                              "Number of half-spaces (polytope, box, polygon).");
  shape.def("__repr__", &ShapeRepr);
  Copyable(shape);

  // ---------------------------------------------------------------- scaling
  py::class_<ScalingSettings> settings(m, "ScalingSettings",
                                       "Settings of compute_scaling (tvcbf/collision/scaling.h).");
  settings.def(py::init(&MakeScalingSettings), py::arg("tolerance") = 1e-12, py::arg("max_iterations") = 60,
               py::arg("method") = "raycast", py::arg("fallback_to_interior_point") = true,
               py::arg("compute_gradients") = true, py::arg("closed_form") = true,
               "ScalingSettings(tolerance=1e-12, max_iterations=60, "
               "method='raycast', fallback_to_interior_point=True, compute_gradients=True, closed_form=True).");
  settings.def_readwrite("tolerance", &ScalingSettings::tolerance,
                         "Relative duality gap (IPM) or bracket width (ray cast) at which to stop.");
  settings.def_readwrite("max_iterations", &ScalingSettings::max_iterations, "Iteration cap.");
  settings.def_property(
      "method", [](const ScalingSettings& s) { return EnumName(s.method, kScalingMethods); },
      [](ScalingSettings& s, const std::string& v) { s.method = ParseEnum(v, kScalingMethods, "scaling.method"); },
      "\"raycast\" (support-map ray cast, fast, the default) or \"ipm\" (conic interior-point method, the "
      "reference); \"support_raycast\" / \"interior_point\" are accepted too.");
  settings.def_readwrite("fallback_to_interior_point", &ScalingSettings::fallback_to_interior_point,
                         "With the ray cast: solve again with the IPM when it does not report 'solved'.");
  settings.def_readwrite("compute_gradients", &ScalingSettings::compute_gradients, "Fill grad_A and grad_B.");
  settings.def_readwrite("closed_form", &ScalingSettings::closed_form,
                         "With the ray cast: solve sphere / capsule / box pairs in closed form (certified; the ray "
                         "cast otherwise). False: always the ray cast.");
  settings.def("__repr__", [](const ScalingSettings& s) {
    return "ScalingSettings(tolerance=" + Fmt(s.tolerance) + ", max_iterations=" + std::to_string(s.max_iterations) +
           ", method='" + EnumName(s.method, kScalingMethods) + "')";
  });
  Copyable(settings);

  py::class_<ScalingResult> result(m, "ScalingResult", R"doc(
Result of compute_scaling: alpha* (> 1 separated, <= 1 touching or
overlapping), the witness point p_W, n_W = d alpha*/d r_B, and the pose
gradients grad_A, grad_B (6,) in the convention [d/dp, d/dtheta] (world frame).
)doc");
  result.def_property_readonly(
      "status", [](const ScalingResult& r) { return std::string(ScalingStatusName(r.status)); },
      "\"solved\", \"max_iterations\", \"numerical_error\" or \"invalid_input\".");
  result.def_readonly("alpha", &ScalingResult::alpha, "alpha*, the minimum uniform scaling factor.");
  result.def_property_readonly(
      "p_W", [](const ScalingResult& r) -> Eigen::Vector3d { return r.p_W; }, "Witness point p* (world), (3,).");
  result.def_property_readonly(
      "n_W", [](const ScalingResult& r) -> Eigen::Vector3d { return r.n_W; }, "d alpha*/d r_B (world, 1/m), (3,).");
  result.def_property_readonly(
      "grad_A", [](const ScalingResult& r) -> Vector6d { return r.grad_A; }, "d alpha*/d pose_A, (6,).");
  result.def_property_readonly(
      "grad_B", [](const ScalingResult& r) -> Vector6d { return r.grad_B; }, "d alpha*/d pose_B, (6,).");
  result.def_readonly("iterations", &ScalingResult::iterations, "Iterations used (ray cast + IPM on fallback).");
  result.def_property_readonly("ok", &ScalingResult::ok, "status == 'solved'.");
  result.def("__repr__", [](const ScalingResult& r) {
    return "<ScalingResult status=" + std::string(ScalingStatusName(r.status)) + " alpha=" + Fmt(r.alpha) +
           " iterations=" + std::to_string(r.iterations) + ">";
  });
  Copyable(result);

  py::class_<SignedDistanceResult> sdr(m, "SignedDistanceResult", R"doc(
Result of distance(): the signed distance (m, < 0 in contact: minus the
penetration depth), witness points p_A on A and p_B on B (world), and
contact. Separated: FCL's nearest points, distance = |p_B - p_A|. In
contact: minus FCL's depth, and the deepest points (A's support point along
FCL's contact normal n, from A to B, and B's along -n).
)doc");
  sdr.def_readonly("distance", &SignedDistanceResult::distance, "Signed distance (m).");
  sdr.def_property_readonly(
      "p_A", [](const SignedDistanceResult& r) -> Eigen::Vector3d { return r.p_A; }, "Witness point on A (3,).");
  sdr.def_property_readonly(
      "p_B", [](const SignedDistanceResult& r) -> Eigen::Vector3d { return r.p_B; }, "Witness point on B (3,).");
  sdr.def_readonly("contact", &SignedDistanceResult::contact, "True when A and B touch or overlap.");
  sdr.def("__repr__", [](const SignedDistanceResult& r) {
    return "<SignedDistanceResult distance=" + Fmt(r.distance) + " contact=" + (r.contact ? "True" : "False") + ">";
  });
  Copyable(sdr);
  m.def("distance", &SignedDistance, py::arg("A"), py::arg("X_A"), py::arg("B"), py::arg("X_B"), R"doc(
Ground truth: the signed distance between shape A at pose X_A and shape B at
X_B, with witness points, computed by FCL (an independent reference for
alpha*: alpha* > 1 exactly when distance > 0). ValueError for a non-rigid pose
or a padded_polygon (FCL has none).
)doc");

  m.def(
      "compute_scaling",
      [](const Shape& A, const Pose& X_A, const Shape& B, const Pose& X_B, double scale_A, double scale_B,
         std::optional<std::string> method, std::optional<ScalingSettings> settings) {
        ScalingSettings s = settings.value_or(ScalingSettings{});
        if (method) s.method = ParseEnum(*method, kScalingMethods, "method");
        return ComputeScaling(A, X_A, scale_A, B, X_B, scale_B, s);
      },
      py::arg("A"), py::arg("X_A"), py::arg("B"), py::arg("X_B"), py::arg("scale_A") = 1.0, py::arg("scale_B") = 1.0,
      py::arg("method") = py::none(), py::arg("settings") = py::none(), R"doc(
Minimum uniform scaling factor alpha* between shape A at pose X_A and shape B
at pose X_B (each scaled about its own origin, optionally pre-scaled by
scale_A, scale_B), with its exact pose gradients.

method: "raycast" (default) or "ipm"; it overrides settings.method when given.
Never raises for a bad pose: a non-finite pose or scale gives status
"invalid_input" (alpha = 0, treated as collision).
)doc");
}

}  // namespace tvcbf::python
