#pragma once
// Shared helpers of the tvcbf Python bindings: size-checked numpy -> Eigen
// conversions that report problems as std::invalid_argument naming the field
// (pybind11 turns that into ValueError with the same message), string <->
// enum tables, and nlohmann::json -> Python objects.

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <optional>
#include <tuple>
#include <type_traits>
#include <utility>

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/collision/scaling.h"
#include "tvcbf/common/enum_names.h"
#include "tvcbf/geometry/pose.h"
#include "tvcbf/common/check.h"

namespace tvcbf::python {

namespace py = pybind11;

// ------------------------------------------------------------------ numpy -> Eigen

/// Any Python object, shown as numpy.typing.ArrayLike in signatures; the
/// To* functions below convert it (ValueError naming the field on a bad one).
class ArrayLike : public py::object {
 public:
  using py::object::object;
  ArrayLike() = default;
  static bool check_(py::handle h) { return h.ptr() != nullptr; }
};

/// Any 1-D array-like of numbers (or an (n, 1) / (1, n) array) -> vector.
/// n >= 0: required size. Throws std::invalid_argument "<field> must ...".
Eigen::VectorXd ToVector(py::handle obj, const std::string& field, int n = -1);
/// A 2-D array-like of numbers -> matrix; rows / cols >= 0: required sizes.
Eigen::MatrixXd ToMatrix(py::handle obj, const std::string& field, int rows = -1, int cols = -1);
Eigen::Vector3d ToVec3(py::handle obj, const std::string& field);
/// (2,) -> (x, y, 0) or (3,) as it is: a planar or spatial point / velocity.
Eigen::Vector3d ToVec3OrPlanar(py::handle obj, const std::string& field);
Eigen::Vector4d ToVec4(py::handle obj, const std::string& field);
Vector6d ToVec6(py::handle obj, const std::string& field);
Eigen::Matrix3d ToMat3(py::handle obj, const std::string& field);

/// Conversion by target type (used by EigenProperty): fixed sizes are
/// checked, dynamic ones take any size.
template <class M>
M FromPython(py::handle obj, const std::string& field) {
  if constexpr (M::ColsAtCompileTime == 1 && M::RowsAtCompileTime == Eigen::Dynamic) {
    return ToVector(obj, field);
  } else if constexpr (M::ColsAtCompileTime == 1) {
    return ToVector(obj, field, M::RowsAtCompileTime);
  } else if constexpr (M::RowsAtCompileTime == Eigen::Dynamic) {
    return ToMatrix(obj, field);
  } else {
    return ToMatrix(obj, field, M::RowsAtCompileTime, M::ColsAtCompileTime);
  }
}

/// A read-write attribute for an Eigen member: the getter returns a copy (a
/// new numpy array), the setter takes any array-like of the right size and
/// raises ValueError naming `field` otherwise.
template <class C, class M, class... Options>
void EigenProperty(py::class_<C, Options...>& cls, const char* name, M C::*member, const std::string& field,
                   const char* doc) {
  cls.def_property(
      name, [member](const C& c) -> M { return c.*member; },
      [member, field](C& c, ArrayLike v) { c.*member = FromPython<M>(v, field); }, doc);
}

/// __copy__ / __deepcopy__ for a copyable value type.
template <class C, class... Options>
void Copyable(py::class_<C, Options...>& cls) {
  cls.def("__copy__", [](const C& c) { return C(c); });
  cls.def(
      "__deepcopy__", [](const C& c, py::dict) { return C(c); }, py::arg("memo"));
}

// ------------------------------------------------------------------ enums as strings

// The core's tables (NamesOf, next to each enum: tvcbf/common/enum_names.h);
// Python takes and returns the same names as the scenario files.

/// Scaling methods: the short names first (what the getters return), then the
/// C++ names (kScalingMethodNames) as aliases.
template <class E, size_t N>
using AliasTable = std::array<std::pair<std::string_view, E>, N>;
inline constexpr AliasTable<ScalingMethod, 4> kScalingMethods{{{"raycast", ScalingMethod::kSupportRaycast},
                                                              {"ipm", ScalingMethod::kInteriorPoint},
                                                              {"support_raycast", ScalingMethod::kSupportRaycast},
                                                              {"interior_point", ScalingMethod::kInteriorPoint}}};

std::string QuotedChoices(const std::string_view* names, size_t n);

/// The value of the core enum E named `value`, or ValueError "<field> must be one of ...".
template <class E>
E ParseEnum(const std::string& value, const std::string& field) {
  if (const std::optional<E> e = EnumFromName<E>(value)) return *e;
  const auto& table = NamesOf(E{});
  std::array<std::string_view, std::tuple_size_v<std::decay_t<decltype(table)>>> names;
  for (size_t i = 0; i < names.size(); ++i) names[i] = table[i].name;
  throw InputError(field + " must be one of " + QuotedChoices(names.data(), names.size()) + ", got \"" +
                              value + "\"");
}

/// A read-write string attribute for an enum member, named by the core's table.
template <class C, class E, class... Options>
void EnumProperty(py::class_<C, Options...>& cls, const char* name, E C::*member, const char* doc) {
  cls.def_property(
      name, [member](const C& c) { return std::string(tvcbf::EnumName(c.*member)); },
      [member, name](C& c, const std::string& v) { c.*member = ParseEnum<E>(v, name); }, doc);
}

template <class E, size_t N>
E ParseEnum(const std::string& value, const AliasTable<E, N>& table, const std::string& field) {
  for (const auto& [name, e] : table) {
    if (name == value) return e;
  }
  std::array<std::string_view, N> names;
  for (size_t i = 0; i < N; ++i) names[i] = table[i].first;
  throw InputError(field + " must be one of " + QuotedChoices(names.data(), N) + ", got \"" + value + "\"");
}

template <class E, size_t N>
std::string EnumName(E value, const AliasTable<E, N>& table) {
  for (const auto& [name, e] : table) {
    if (e == value) return std::string(name);
  }
  return "unknown";
}

// ------------------------------------------------------------------ json -> Python

/// Objects -> dict (key order kept), arrays -> list, numbers -> int / float
/// (+-inf and NaN kept), null -> None.
py::object JsonToPython(const nlohmann::json& j);
py::object JsonToPython(const nlohmann::ordered_json& j);

// ------------------------------------------------------------------ module parts

void BindGeometry(py::module_& m);    // Pose, Shape, compute_scaling (geometry.cc)
void BindFilter(py::module_& m);      // barrier and safety filter (filter.cc)
void BindEstimation(py::module_& m);  // CvKalmanFilter, PoseEkf (estimation.cc)
void BindKinematics(py::module_& m);  // RobotModel, RobotData, FK, Jacobians (kinematics.cc)
void BindScenario(py::module_& m);    // load_scenario, run_scenario (scenario.cc)
void BindRobotIo(py::module_& m);     // load_robot, URDF robots, meshes, hulls, self-collision pairs (robot_io.cc)

}  // namespace tvcbf::python

namespace pybind11::detail {
template <>
struct handle_type_name<tvcbf::python::ArrayLike> {
  static constexpr auto name = const_name("numpy.typing.ArrayLike");
};
}  // namespace pybind11::detail
