#include "tvcbf/io/shape_json.h"

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace tvcbf::io {
namespace {

using nlohmann::json;

constexpr std::array<std::string_view, 2> kPoseKeys = {"position", "quaternion"};

// "path.key", or "key" at the top level.
std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string Index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// A key as a JSON string literal, ASCII-only (safe to embed anywhere).
std::string Quote(std::string_view s) {
  return json(std::string(s)).dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
}

// Re-throws a library validation message with `path` in front. Shape messages
// read "<type>.<field> <what>", Pose messages "<field> <what>".
[[noreturn]] void Rethrow(const std::invalid_argument& e, const std::string& path, std::string_view strip) {
  std::string_view msg = e.what();
  if (!strip.empty() && msg.starts_with(strip)) msg.remove_prefix(strip.size());
  throw JsonInputError(Join(path, msg));
}

Eigen::VectorXd ParseFixed(const json& j, const std::string& path, int n) {
  if (!j.is_array()) ThrowInputError<JsonInputError>(path, "must be an array of " + std::to_string(n) + " numbers, got " + DescribeJson(j));
  if (j.size() != static_cast<std::size_t>(n)) {
    ThrowInputError<JsonInputError>(path, "must have " + std::to_string(n) + " entries, got " + std::to_string(j.size()));
  }
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = ParseNumber(j[static_cast<std::size_t>(i)], Index(path, i));
  return v;
}

}  // namespace

namespace {

// Appends a compact rendering of j to out, stopping once out exceeds `limit`
// characters (so the recursion depth is bounded too: every level adds a
// bracket, which matters for maliciously deep input).
void AppendJson(const json& j, std::string& out, std::size_t limit) {
  if (out.size() > limit) return;
  if (j.is_array()) {
    out += '[';
    bool first = true;
    for (const json& e : j) {
      if (out.size() > limit) return;
      if (!first) out += ',';
      first = false;
      AppendJson(e, out, limit);
    }
    out += ']';
  } else if (j.is_object()) {
    out += '{';
    bool first = true;
    for (const auto& item : j.items()) {
      if (out.size() > limit) return;
      if (!first) out += ',';
      first = false;
      out += Quote(item.key());
      out += ':';
      AppendJson(item.value(), out, limit);
    }
    out += '}';
  } else if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    const double v = j.get<double>();
    out += std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  } else {
    out += j.dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
  }
}

}  // namespace

std::string DescribeJson(const json& j) {
  constexpr std::size_t kMax = 60;
  std::string s;
  AppendJson(j, s, kMax);
  if (s.size() > kMax) {
    s.resize(kMax - 3);
    s += "...";
  }
  return s;
}

void RequireObject(const json& j, const std::string& path) {
  if (!j.is_object()) ThrowInputError<JsonInputError>(path.empty() ? "input" : path, "must be an object, got " + DescribeJson(j));
}

void RequireKnownKeys(const json& j, const std::string& path, std::span<const std::string_view> allowed,
                      std::string_view hint) {
  for (const auto& item : j.items()) {
    bool known = false;
    for (std::string_view k : allowed) known = known || item.key() == k;
    if (known) continue;
    std::string list;
    for (std::string_view k : allowed) list += (list.empty() ? "" : ", ") + Quote(k);
    std::string where = path.empty() ? "input" : path;
    throw JsonInputError(where + " has unknown key " + Quote(item.key()) + " (allowed" +
                         (hint.empty() ? "" : " " + std::string(hint)) + ": " + list + ")");
  }
}

const json& RequireMember(const json& j, const std::string& path, std::string_view key, std::string_view why) {
  const auto it = j.find(key);
  if (it == j.end()) throw JsonInputError(Join(path, key) + " is required" + std::string(why));
  return *it;
}

double ParseNumber(const json& j, const std::string& path) {
  if (!j.is_number()) ThrowInputError<JsonInputError>(path, "must be a number, got " + DescribeJson(j));
  return j.get<double>();
}

Eigen::Vector3d ParseVector3(const json& j, const std::string& path) { return ParseFixed(j, path, 3); }

Eigen::Vector4d ParseVector4(const json& j, const std::string& path) { return ParseFixed(j, path, 4); }

Eigen::VectorXd ParseVectorX(const json& j, const std::string& path) {
  if (!j.is_array()) ThrowInputError<JsonInputError>(path, "must be an array of numbers, got " + DescribeJson(j));
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = ParseNumber(j[i], Index(path, i));
  return v;
}

Eigen::MatrixXd ParseMatrixRows(const json& j, const std::string& path, int cols) {
  if (!j.is_array()) {
    ThrowInputError<JsonInputError>(path, "must be an array of rows (each an array of " + std::to_string(cols) + " numbers), got " +
                   DescribeJson(j));
  }
  Eigen::MatrixXd M(static_cast<Eigen::Index>(j.size()), cols);
  for (std::size_t i = 0; i < j.size(); ++i) {
    M.row(static_cast<Eigen::Index>(i)) = ParseFixed(j[i], Index(path, i), cols).transpose();
  }
  return M;
}

ShapeType ParseShapeType(const json& name, const std::string& path) {
  if (name.is_string()) {
    if (const auto t = EnumFromName<ShapeType>(name.get_ref<const std::string&>())) return *t;
  }
  ThrowInputError<JsonInputError>(path, "must be one of " + EnumNameList<ShapeType>(", ", "\"") + ", got " + DescribeJson(name));
}

Shape ParseShape(const json& j, const std::string& path, std::span<const std::string_view> other_keys) {
  RequireObject(j, path);
  const ShapeType type = ParseShapeType(RequireMember(j, path, "type"), Join(path, "type"));
  const std::string type_name(ShapeTypeName(type));
  const std::string for_type = " for type " + Quote(type_name);

  std::vector<std::string_view> allowed = {"type"};
  for (std::string_view k : ShapeParameterNames(type)) allowed.push_back(k);
  for (std::string_view k : other_keys) allowed.push_back(k);
  RequireKnownKeys(j, path, allowed, "for type " + Quote(type_name));

  const auto member = [&](std::string_view key) -> const json& { return RequireMember(j, path, key, for_type); };
  const auto number = [&](std::string_view key) { return ParseNumber(member(key), Join(path, key)); };
  const auto vector3 = [&](std::string_view key) { return ParseVector3(member(key), Join(path, key)); };
  const auto vectorx = [&](std::string_view key) { return ParseVectorX(member(key), Join(path, key)); };
  const auto rows = [&](std::string_view key, int cols) { return ParseMatrixRows(member(key), Join(path, key), cols); };

  try {
    switch (type) {
      case ShapeType::kSphere: return Shape::Sphere(number("radius"));
      case ShapeType::kCapsule: {
        const double radius = number("radius");
        return Shape::Capsule(radius, number("length"));
      }
      case ShapeType::kCylinder: {
        const double radius = number("radius");
        return Shape::Cylinder(radius, number("length"));
      }
      case ShapeType::kCone: {
        const double height = number("height");
        return Shape::Cone(height, number("half_angle"));
      }
      case ShapeType::kEllipsoid: return Shape::Ellipsoid(vector3("semi_axes"));
      case ShapeType::kBox: return Shape::Box(vector3("size"));
      case ShapeType::kPolytope: {
        const Eigen::MatrixXd A = rows("A", 3);
        return Shape::Polytope(A, vectorx("b"));
      }
      case ShapeType::kPaddedPolygon: {
        const Eigen::MatrixXd C = rows("C", 2);
        const Eigen::VectorXd d = vectorx("d");
        return Shape::PaddedPolygon(C, d, number("radius"));
      }
    }
  } catch (const JsonInputError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    Rethrow(e, path, type_name + ".");
  }
  ThrowInputError<JsonInputError>(Join(path, "type"), "is not supported, got " + Quote(type_name));
}

Pose ParsePose(const json& j, const std::string& path) {
  RequireObject(j, path);
  const Eigen::Vector3d p = ParseVector3(RequireMember(j, path, "position"), Join(path, "position"));
  Eigen::Vector4d q(1, 0, 0, 0);
  if (const auto it = j.find("quaternion"); it != j.end()) q = ParseVector4(*it, Join(path, "quaternion"));
  try {
    return Pose::FromPositionQuaternion(p, q);
  } catch (const std::invalid_argument& e) {
    // The library's message reads "<field> must be ..., got <Eigen-formatted
    // vector>"; show the value as it was written in the input instead.
    const std::string_view msg = e.what();
    for (std::string_view key : kPoseKeys) {
      const auto got = msg.rfind(", got ");
      const auto it = j.find(key);
      if (msg.starts_with(std::string(key) + " ") && got != std::string_view::npos && it != j.end()) {
        throw JsonInputError(Join(path, msg.substr(0, got)) + ", got " + DescribeJson(*it));
      }
    }
    Rethrow(e, path, "");
  }
}

Body ParseBody(const json& j, const std::string& path) {
  Shape shape = ParseShape(j, path, kPoseKeys);
  return Body{std::move(shape), ParsePose(j, path)};
}

}  // namespace tvcbf::io
