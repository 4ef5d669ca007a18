#include "tvcbf/io/robot_file.h"

#include <array>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "tvcbf/io/urdf_loader.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/io/shape_json.h"

namespace tvcbf::io {
namespace {

using nlohmann::json;

std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string RequireString(const json& obj, const std::string& path, std::string_view key) {
  const json& v = RequireMember(obj, path, key);
  if (!v.is_string() || v.get_ref<const std::string&>().empty()) {
    ThrowInputError<JsonInputError>(Join(path, key), "must be a non-empty string, got " + DescribeJson(v));
  }
  return v.get<std::string>();
}

std::string OptionalString(const json& obj, const std::string& path, std::string_view key) {
  const auto it = obj.find(key);
  if (it == obj.end()) return {};
  if (!it->is_string()) ThrowInputError<JsonInputError>(Join(path, key), "must be a string, got " + DescribeJson(*it));
  return it->get<std::string>();
}

std::string FrameList(const ChainModel& chain) {
  std::string list;
  for (const ChainFrame& f : chain.frames()) list += (list.empty() ? "" : ", ") + f.name;
  return list;
}

// base_pose (optional) sets the chain's base pose.
void ApplyBasePose(const json& doc, ChainModel* chain) {
  if (const auto it = doc.find("base_pose"); it != doc.end()) {
    static constexpr std::array<std::string_view, 2> kPose = {"position", "quaternion"};
    RequireObject(*it, "base_pose");
    RequireKnownKeys(*it, "base_pose", kPose);
    chain->set_base_pose(ParsePose(*it, "base_pose"));
  }
}

// Each entry of `primitives`: its shape, link frame, X_LP and name, given to `use`.
template <class Use>
void ForEachPrimitive(const json& doc, const ChainModel& chain, Use&& use) {
  const json& prims = RequireMember(doc, "", "primitives");
  if (!prims.is_array()) ThrowInputError<JsonInputError>("primitives", "must be a list, got " + DescribeJson(prims));
  for (size_t i = 0; i < prims.size(); ++i) {
    static constexpr std::array<std::string_view, 4> kOther = {"name", "link", "position", "quaternion"};
    const std::string p = "primitives." + std::to_string(i);
    const json& e = prims[i];
    const Shape shape = ParseShape(e, p, kOther);
    const std::string link = RequireString(e, p, "link");
    if (!chain.HasFrame(link)) {
      ThrowInputError<JsonInputError>(Join(p, "link"), DescribeJson(e["link"]) + " is not in the chain " + chain.frame(0).name +
                                                           " -> " + chain.frames().back().name + " (links: " + FrameList(chain) + ")");
    }
    json placed = e;
    if (!placed.contains("position")) placed["position"] = json::array({0, 0, 0});
    use(shape, chain.FrameIndex(link), ParsePose(placed, p), OptionalString(e, p, "name"));
  }
}

}  // namespace

RobotModel ParseRobotFile(const json& doc, const std::string& file) {
  try {
    static constexpr std::array<std::string_view, 5> kTop = {"urdf", "base_link", "tip_link", "base_pose", "primitives"};
    RequireObject(doc, "robot file");
    RequireKnownKeys(doc, "robot file", kTop);
    const std::string urdf = RequireString(doc, "", "urdf");
    const std::string base_link = RequireString(doc, "", "base_link");
    const std::string tip_link = RequireString(doc, "", "tip_link");

    std::filesystem::path urdf_path(urdf);
    if (urdf_path.is_relative()) urdf_path = std::filesystem::path(file).parent_path() / urdf_path;
    RobotModel robot;
    try {
      robot.chain = ChainFromUrdfFile(urdf_path.lexically_normal().string(), base_link, tip_link);
    } catch (const UrdfError& e) {
      throw RobotFileError(file + ": " + e.what());
    }

    ApplyBasePose(doc, &robot.chain);
    ForEachPrimitive(doc, robot.chain, [&](const Shape& shape, int frame, const Pose& X_LP, const std::string& name) {
      robot.AddPrimitive(shape, frame, X_LP, name);
    });
    return robot;
  } catch (const RobotFileError&) {
    throw;
  } catch (const std::invalid_argument& e) {  // JsonInputError and the library's InputError
    throw RobotFileError(file + ": " + e.what());
  }
}

void ApplyCollisionFile(const std::string& file, RobotModel* robot) {
  json doc;
  try {
    doc = LoadYamlFile(file);
  } catch (const ScenarioError& e) {
    throw RobotFileError(e.what());
  }
  try {
    static constexpr std::array<std::string_view, 5> kTop = {"urdf", "base_link", "tip_link", "base_pose", "primitives"};
    RequireObject(doc, "collision file");
    RequireKnownKeys(doc, "collision file", kTop);
    ApplyBasePose(doc, &robot->chain);
    ForEachPrimitive(doc, robot->chain, [&](const Shape& shape, int frame, const Pose& X_LP, const std::string& name) {
      for (int k = 0; k < robot->num_primitives() && !name.empty(); ++k) {
        if (robot->attachments[k].name != name) continue;
        RobotModel single(robot->chain);
        single.AddPrimitive(shape, frame, X_LP, name);  // validates the pose
        robot->shapes[k] = shape;
        robot->attachments[k] = single.attachments[0];
        return;
      }
      robot->AddPrimitive(shape, frame, X_LP, name);
    });
  } catch (const RobotFileError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw RobotFileError(file + ": " + e.what());
  }
}

namespace {

// A URDF handed to the robot-file loader: by extension, or text starting with '<'.
bool LooksLikeUrdf(const std::string& file) {
  const size_t dot = file.find_last_of('.');
  const std::string ext = dot == std::string::npos ? std::string() : file.substr(dot + 1);
  if (ext == "urdf" || ext == "xacro") return true;
  std::ifstream in(file, std::ios::binary);
  char buf[512];
  in.read(buf, sizeof buf);
  std::string head(buf, static_cast<size_t>(in.gcount()));
  if (head.rfind("\xEF\xBB\xBF", 0) == 0) head.erase(0, 3);
  const size_t i = head.find_first_not_of(" \t\r\n");
  return i != std::string::npos && head[i] == '<';
}

}  // namespace

RobotModel LoadRobotFile(const std::string& file) {
  if (LooksLikeUrdf(file)) {
    throw RobotFileError(file + ": this is a URDF (XML), and LoadRobotFile reads robot files (YAML: urdf, "
                                "base_link, tip_link, primitives); load a URDF with io::LoadUrdfRobot (urdf_robot.h)");
  }
  json doc;
  try {
    doc = LoadYamlFile(file);  // messages start with the file
  } catch (const ScenarioError& e) {
    throw RobotFileError(e.what());
  }
  return ParseRobotFile(doc, file);
}

}  // namespace tvcbf::io
