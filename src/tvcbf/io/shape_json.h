#pragma once
// JSON -> tvcbf geometry (Shape, Pose), for the command-line tool and the
// scenario loader. The library core knows nothing about JSON; all of it is
// here. The JSON format is documented in docs/cli.md.
//
// Every parse function takes `path`, the location of its argument in the
// document (e.g. "pairs[3].a"), and reports any problem by throwing
// JsonInputError whose message starts with the full path of the offending
// field and includes the offending value:
//
//   pairs[3].a.radius must be finite and > 0, got -1
//   pairs[0].b.position must have 3 entries, got 2
//   pairs[1].a has unknown key "radus" (allowed for type "sphere": "type", "radius", ...)
//
// Shape and Pose validation is the library's (Shape::Sphere etc. and
// Pose::FromPositionQuaternion throw std::invalid_argument); its messages
// are reused with the path put in front.

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"
#include "tvcbf/io/errors.h"

namespace tvcbf::io {


/// A shape placed in the world.
struct Body {
  Shape shape;
  Pose pose;
};

/// Parses a SHAPE object: {"type": ..., "position": [x, y, z],
/// "quaternion": [w, x, y, z] (optional, default identity), parameters...}.
/// Any other key is an error.
Body ParseBody(const nlohmann::json& j, const std::string& path);

/// Parses "type" and the type's parameters from the object `j`. Keys other
/// than "type", the type's parameters and `other_keys` (handled by the
/// caller, e.g. "position") are an error.
Shape ParseShape(const nlohmann::json& j, const std::string& path, std::span<const std::string_view> other_keys = {});

/// Parses "position" (required) and "quaternion" (optional, default
/// [1, 0, 0, 0]; normalised) from the object `j`; other keys are ignored.
Pose ParsePose(const nlohmann::json& j, const std::string& path);

/// The shape type named `name` ("sphere", ...), or throws JsonInputError for `path`.
ShapeType ParseShapeType(const nlohmann::json& name, const std::string& path);

// ------------------------------------------------------------ building blocks
// All throw JsonInputError naming `path`.

/// Requires `j` to be an object.
void RequireObject(const nlohmann::json& j, const std::string& path);
/// Requires every key of the object `j` to be one of `allowed`; `hint`
/// (if not empty) is appended to the message, e.g. "(a sphere takes ...)".
void RequireKnownKeys(const nlohmann::json& j, const std::string& path, std::span<const std::string_view> allowed,
                      std::string_view hint = {});
/// The member `key` of the object `j`, or throws "<path>.<key> is required<why>".
const nlohmann::json& RequireMember(const nlohmann::json& j, const std::string& path, std::string_view key,
                                    std::string_view why = {});

/// A JSON number (integer or floating point; booleans are not numbers).
double ParseNumber(const nlohmann::json& j, const std::string& path);
/// An array of exactly 3 (or 4) numbers.
Eigen::Vector3d ParseVector3(const nlohmann::json& j, const std::string& path);
Eigen::Vector4d ParseVector4(const nlohmann::json& j, const std::string& path);
/// An array of numbers, any length.
Eigen::VectorXd ParseVectorX(const nlohmann::json& j, const std::string& path);
/// An array of rows, each an array of exactly `cols` numbers (zero rows allowed).
Eigen::MatrixXd ParseMatrixRows(const nlohmann::json& j, const std::string& path, int cols);

/// A short rendering of a JSON value for messages (at most ~60 characters).
std::string DescribeJson(const nlohmann::json& j);

// ------------------------------------------------------------ output

/// A JSON array of the entries of a vector. Callers must make sure the
/// entries are finite (nlohmann would print NaN/Inf as null).
template <typename Derived>
nlohmann::ordered_json VectorToJson(const Eigen::MatrixBase<Derived>& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(static_cast<double>(v(i)));
  return a;
}

}  // namespace tvcbf::io
