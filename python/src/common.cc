#include "common.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include "tvcbf/common/check.h"

namespace tvcbf::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string Repr(py::handle obj) {
  std::string r = py::repr(obj).cast<std::string>();
  if (r.size() > 80) r = r.substr(0, 77) + "...";
  return r;
}

std::string ShapeString(const Array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i);
  os << (a.ndim() == 1 ? ",)" : ")");
  return os.str();
}

Array Ensure(py::handle obj, const std::string& field) {
  if (obj.is_none()) throw InputError(field + " must be an array of numbers, got None");
  Array a = Array::ensure(obj);
  if (!a) throw InputError(field + " must be an array of numbers, got " + Repr(obj));
  return a;
}

}  // namespace

Eigen::VectorXd ToVector(py::handle obj, const std::string& field, int n) {
  const Array a = Ensure(obj, field);
  const bool vector_like = a.ndim() == 1 || (a.ndim() == 2 && (a.shape(0) == 1 || a.shape(1) == 1));
  if (!vector_like || (n >= 0 && a.size() != n)) {
    const std::string want = n >= 0 ? "a vector of " + std::to_string(n) + " numbers" : "a 1-D array of numbers";
    throw InputError(field + " must be " + want + ", got shape " + ShapeString(a));
  }
  Eigen::VectorXd v(a.size());
  for (py::ssize_t i = 0; i < a.size(); ++i) v[i] = a.data()[i];
  return v;
}

Eigen::MatrixXd ToMatrix(py::handle obj, const std::string& field, int rows, int cols) {
  const Array a = Ensure(obj, field);
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols)) {
    std::string want = "a 2-D array";
    if (rows >= 0 || cols >= 0) {
      want = "a " + (rows >= 0 ? std::to_string(rows) : std::string("n")) + " x " +
             (cols >= 0 ? std::to_string(cols) : std::string("n")) + " matrix";
    }
    throw InputError(field + " must be " + want + ", got shape " + ShapeString(a));
  }
  Eigen::MatrixXd M(a.shape(0), a.shape(1));
  for (py::ssize_t r = 0; r < a.shape(0); ++r) {
    for (py::ssize_t c = 0; c < a.shape(1); ++c) M(r, c) = *a.data(r, c);
  }
  return M;
}

Eigen::Vector3d ToVec3(py::handle obj, const std::string& field) { return ToVector(obj, field, 3); }
Eigen::Vector3d ToVec3OrPlanar(py::handle obj, const std::string& field) {
  const Eigen::VectorXd v = ToVector(obj, field);
  if (v.size() == 2) return Eigen::Vector3d(v[0], v[1], 0);
  if (v.size() == 3) return v;
  throw InputError(field + " must have 2 (x, y) or 3 entries, got " + std::to_string(v.size()));
}
Eigen::Vector4d ToVec4(py::handle obj, const std::string& field) { return ToVector(obj, field, 4); }
Vector6d ToVec6(py::handle obj, const std::string& field) { return ToVector(obj, field, 6); }
Eigen::Matrix3d ToMat3(py::handle obj, const std::string& field) { return ToMatrix(obj, field, 3, 3); }

std::string QuotedChoices(const std::string_view* names, size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    if (i) s += i + 1 == n ? " or " : ", ";
    s += "\"" + std::string(names[i]) + "\"";
  }
  return s;
}

namespace {

template <class Json>
py::object Convert(const Json& j) {
  if (j.is_object()) {
    py::dict d;
    for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = Convert(it.value());
    return d;
  }
  if (j.is_array()) {
    py::list l;
    for (const auto& x : j) l.append(Convert(x));
    return l;
  }
  if (j.is_string()) return py::str(j.template get<std::string>());
  if (j.is_boolean()) return py::bool_(j.template get<bool>());
  if (j.is_number_unsigned()) return py::int_(j.template get<std::uint64_t>());
  if (j.is_number_integer()) return py::int_(j.template get<std::int64_t>());
  if (j.is_number()) return py::float_(j.template get<double>());
  return py::none();
}

}  // namespace

py::object JsonToPython(const nlohmann::json& j) { return Convert(j); }
py::object JsonToPython(const nlohmann::ordered_json& j) { return Convert(j); }

}  // namespace tvcbf::python
