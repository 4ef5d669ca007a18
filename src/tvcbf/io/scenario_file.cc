#include "tvcbf/io/scenario_file.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "tvcbf/common/format.h"
#include "tvcbf/hull/convex_hull.h"
#include "tvcbf/io/mesh_file.h"
#include "tvcbf/io/robot_file.h"
#include "tvcbf/io/urdf_robot.h"
#include "tvcbf/io/shape_json.h"
#include "tvcbf/io/yaml.h"

namespace tvcbf::io {
namespace {

using nlohmann::json;

std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string At(const std::string& path, size_t i) { return path + "." + std::to_string(i); }

// ------------------------------------------------------------------ field readers

double Number(const json& obj, const std::string& path, std::string_view key, double fallback) {
  const auto it = obj.find(key);
  return it == obj.end() ? fallback : ParseNumber(*it, Join(path, key));
}

int Integer(const json& obj, const std::string& path, std::string_view key, int fallback, int lo, int hi) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (!it->is_number_integer() && !it->is_number_unsigned()) {
    ThrowInputError<JsonInputError>(Join(path, key), "must be an integer, got " + DescribeJson(*it));
  }
  const long long v = it->get<long long>();
  if (v < lo || v > hi) ThrowInputError<JsonInputError>(Join(path, key), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  return static_cast<int>(v);
}

Eigen::Vector3d Vec3(const json& obj, const std::string& path, std::string_view key, const Eigen::Vector3d& fallback) {
  const auto it = obj.find(key);
  return it == obj.end() ? fallback : ParseVector3(*it, Join(path, key));
}

Eigen::Vector2d Vec2(const json& obj, const std::string& path, std::string_view key, const Eigen::Vector2d& fallback) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  const Eigen::VectorXd v = ParseVectorX(*it, Join(path, key));
  if (v.size() != 2) ThrowInputError<JsonInputError>(Join(path, key), "must have 2 entries, got " + std::to_string(v.size()));
  return v;
}

std::string String(const json& obj, const std::string& path, std::string_view key, const std::string& fallback) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (!it->is_string()) ThrowInputError<JsonInputError>(Join(path, key), "must be a string, got " + DescribeJson(*it));
  return it->get<std::string>();
}

// An enum named by its table (NamesOf, next to the enum); the message lists the names.
template <typename E>
E Enum(const json& obj, const std::string& path, std::string_view key, E fallback) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (it->is_string()) {
    if (const std::optional<E> v = EnumFromName<E>(it->get<std::string>())) return *v;
  }
  ThrowInputError<JsonInputError>(Join(path, key), "must be one of " + EnumNameList<E>() + "; got " + DescribeJson(*it));
}

const json& Object(const json& obj, const std::string& path, std::string_view key) {
  static const json kEmpty = json::object();
  const auto it = obj.find(key);
  if (it == obj.end()) return kEmpty;
  RequireObject(*it, Join(path, key));
  return *it;
}

const json& Array(const json& obj, const std::string& path, std::string_view key, bool required) {
  static const json kEmpty = json::array();
  const auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) ThrowInputError<JsonInputError>(Join(path, key), "is required");
    return kEmpty;
  }
  if (!it->is_array()) ThrowInputError<JsonInputError>(Join(path, key), "must be a list, got " + DescribeJson(*it));
  return *it;
}

void Keys(const json& obj, const std::string& path, std::initializer_list<std::string_view> keys) {
  RequireKnownKeys(obj, path.empty() ? std::string("scenario") : path, std::span<const std::string_view>(keys.begin(), keys.size()));
}

// ------------------------------------------------------------------ sections

void ParseRobot(const json& r, sim::RobotSpec* robot) {
  const std::string p = "robot";
  Keys(r, p, {"start", "u_min", "u_max", "primitives"});
  robot->start = Vec3(r, p, "start", robot->start);
  robot->u_min = Vec2(r, p, "u_min", robot->u_min);
  robot->u_max = Vec2(r, p, "u_max", robot->u_max);
  const json& prims = Array(r, p, "primitives", true);
  bool any_offset = false;
  for (size_t i = 0; i < prims.size(); ++i) {
    static constexpr std::array<std::string_view, 1> kOffset = {"offset"};
    const std::string pp = At(Join(p, "primitives"), i);
    // Rejected before its parameters are asked for (a missing C would hide why).
    if (prims[i].is_object() && prims[i].value("type", json()) == json(ShapeTypeName(ShapeType::kPaddedPolygon))) {
      ThrowInputError<JsonInputError>(Join(pp, "type"),
                                     std::string("must not be padded_polygon for a robot primitive: ") +
                                         sim::kPaddedPolygonReason);
    }
    robot->shapes.push_back(ParseShape(prims[i], pp, kOffset));
    robot->offsets.push_back(Vec3(prims[i], pp, "offset", Eigen::Vector3d::Zero()));
    any_offset = any_offset || prims[i].contains("offset");
  }
  if (!any_offset) robot->offsets.clear();
}

// A per-joint vector: a list of n numbers or one number for every joint.
Eigen::VectorXd JointVector(const json& obj, const std::string& path, std::string_view key, int n,
                            const Eigen::VectorXd& fallback) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (it->is_number()) return Eigen::VectorXd::Constant(n, ParseNumber(*it, Join(path, key)));
  const Eigen::VectorXd v = ParseVectorX(*it, Join(path, key));
  if (v.size() != n) {
    ThrowInputError<JsonInputError>(Join(path, key), "must have " + std::to_string(n) + " entries (one per joint) or be one number, got " +
                              std::to_string(v.size()));
  }
  return v;
}

bool Flag(const json& obj, const std::string& path, std::string_view key, bool fallback) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (!it->is_boolean()) ThrowInputError<JsonInputError>(Join(path, key), "must be true or false, got " + DescribeJson(*it));
  return it->get<bool>();
}

std::string Relative(const std::string& base_dir, const std::string& file) {
  return file.empty() || file.front() == '/' || base_dir.empty() ? file : base_dir + "/" + file;
}

bool IsUrdf(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".urdf";
}

// robot.model: a URDF (with robot.base_link, tip_link, package_dirs,
// collision, fuse_capsules, hull_max_faces) or a robot file.
std::shared_ptr<const RobotModel> LoadArmModel(const json& r, const std::string& p, const std::string& file,
                                               const std::string& base_dir) {
  if (!IsUrdf(file)) {
    for (const char* k : {"base_link", "tip_link", "package_dirs", "collision", "fuse_capsules", "hull_max_faces"}) {
      if (r.contains(k)) {
        ThrowInputError<JsonInputError>(Join(p, k), "is only for a URDF model (robot.model ending in .urdf); a robot file "
                                                    "names its URDF, chain and primitives itself");
      }
    }
    try {
      return std::make_shared<const RobotModel>(LoadRobotFile(file));
    } catch (const std::exception& e) {
      ThrowInputError<JsonInputError>(Join(p, "model"), std::string("could not be loaded: ") + e.what());
    }
  }
  UrdfRobotOptions o;
  o.base_link = String(r, p, "base_link", "");
  o.tip_link = String(r, p, "tip_link", "");
  const json& dirs = Array(r, p, "package_dirs", false);
  for (size_t i = 0; i < dirs.size(); ++i) {
    if (!dirs[i].is_string() || dirs[i].get_ref<const std::string&>().empty()) {
      ThrowInputError<JsonInputError>(At(Join(p, "package_dirs"), i), "must be a non-empty string, got " + DescribeJson(dirs[i]));
    }
    o.package_dirs.push_back(Relative(base_dir, dirs[i].get<std::string>()));
  }
  o.fuse_capsules = Flag(r, p, "fuse_capsules", o.fuse_capsules);
  o.hull_max_faces = Integer(r, p, "hull_max_faces", o.hull_max_faces, kMinHullMaxFaces, kMaxHalfspaces);
  const std::string collision = String(r, p, "collision", "urdf");
  if (collision.empty()) ThrowInputError<JsonInputError>(Join(p, "collision"), "must be urdf or a collision file, got \"\"");
  RobotModel model;
  try {
    model = LoadUrdfRobot(file, o).model;
  } catch (const std::exception& e) {
    ThrowInputError<JsonInputError>(Join(p, "model"), std::string("could not be loaded: ") + e.what());
  }
  if (collision != "urdf") {
    try {
      ApplyCollisionFile(Relative(base_dir, collision), &model);
    } catch (const std::exception& e) {
      ThrowInputError<JsonInputError>(Join(p, "collision"), std::string("could not be loaded: ") + e.what());
    }
  }
  if (model.num_primitives() == 0) {
    ThrowInputError<JsonInputError>(Join(p, "model"), "has no collision primitives on the chain " + model.chain.frame(0).name +
                                                          " -> " + model.chain.frames().back().name +
                                                          " (add <collision> elements or robot.collision)");
  }
  return std::make_shared<const RobotModel>(std::move(model));
}

void ParseArm(const json& r, const std::string& base_dir, sim::ArmSpec* arm) {
  const std::string p = "robot";
  Keys(r, p, {"type", "model", "q0", "qbar", "kp", "kd", "qdot_max", "qddot_max", "lag", "joint_limit_gain", "servo_kp",
              "servo_kd", "base_link", "tip_link", "package_dirs", "collision", "fuse_capsules", "hull_max_faces", "srdf",
              "self_collision", "self_collision_margin"});
  const std::string model = String(r, p, "model", "");
  if (model.empty()) {
    ThrowInputError<JsonInputError>(Join(p, "model"), "is required for an arm (a URDF or a robot file, e.g. ../models/fr3/fr3.urdf)");
  }
  const std::string file = Relative(base_dir, model);
  arm->model = LoadArmModel(r, p, file, base_dir);
  arm->model_file = file;
  arm->self_collision = Flag(r, p, "self_collision", arm->self_collision);
  arm->self_collision_margin = Number(r, p, "self_collision_margin", arm->self_collision_margin);
  if (const std::string srdf = String(r, p, "srdf", ""); !srdf.empty()) {
    try {
      arm->self_collision_disabled = LoadSrdfDisabledCollisions(Relative(base_dir, srdf));
    } catch (const std::exception& e) {
      ThrowInputError<JsonInputError>(Join(p, "srdf"), std::string("could not be loaded: ") + e.what());
    }
  }
  const int n = arm->model->chain.nq();
  if (!r.contains("qbar")) ThrowInputError<JsonInputError>(Join(p, "qbar"), "is required for an arm");
  arm->qbar = JointVector(r, p, "qbar", n, Eigen::VectorXd());
  // Keys left out stay empty: their defaults are the struct's (sim::CompleteDefaults).
  arm->q0 = JointVector(r, p, "q0", n, arm->q0);
  arm->kp = JointVector(r, p, "kp", n, arm->kp);
  arm->kd = JointVector(r, p, "kd", n, arm->kd);
  arm->qdot_max = JointVector(r, p, "qdot_max", n, arm->qdot_max);
  arm->qddot_max = JointVector(r, p, "qddot_max", n, arm->qddot_max);
  arm->lag = Number(r, p, "lag", arm->lag);
  arm->joint_limit_gain = Number(r, p, "joint_limit_gain", arm->joint_limit_gain);
  arm->servo_kp = JointVector(r, p, "servo_kp", n, arm->servo_kp);
  arm->servo_kd = JointVector(r, p, "servo_kd", n, arm->servo_kd);
}

void ParseReference(const json& r, sim::ReferenceSpec* ref) {
  const std::string p = "reference";
  Keys(r, p, {"type", "u", "goal", "kp", "goal_tolerance"});
  ref->type = Enum(r, p, "type", ref->type);
  ref->u = Vec2(r, p, "u", ref->u);
  ref->goal = Vec3(r, p, "goal", ref->goal);
  ref->kp = Number(r, p, "kp", ref->kp);
  ref->goal_tolerance = Number(r, p, "goal_tolerance", ref->goal_tolerance);
  if (ref->type == sim::ReferenceType::kGoal && !r.contains("goal")) ThrowInputError<JsonInputError>(Join(p, "goal"), "is required for type goal");
}

sim::Motion ParseMotion(const json& m, const std::string& p) {
  sim::Motion motion;
  RequireObject(m, p);
  // type: static, a fixed pose (position, quaternion): constant velocity with
  // both velocities zero, and nothing else accepted.
  if (const auto t = m.find("type"); t != m.end() && *t == "static") {
    Keys(m, p, {"type", "position", "quaternion"});
    motion.p0 = Vec3(m, p, "position", motion.p0);
    if (const auto it = m.find("quaternion"); it != m.end()) motion.q0 = ParseVector4(*it, Join(p, "quaternion"));
    return motion;
  }
  Keys(m, p, {"type", "position", "quaternion", "velocity", "angular_velocity", "times", "points", "amplitude",
              "frequency", "phase"});
  if (const auto t = m.find("type"); t != m.end() && !(t->is_string() && EnumFromName<sim::MotionType>(t->get<std::string>()))) {
    ThrowInputError<JsonInputError>(Join(p, "type"), "must be one of " + EnumNameList<sim::MotionType>() +
                                                         ", static; got " + DescribeJson(*t));
  }
  motion.type = Enum(m, p, "type", motion.type);
  motion.p0 = Vec3(m, p, "position", motion.p0);
  if (const auto it = m.find("quaternion"); it != m.end()) motion.q0 = ParseVector4(*it, Join(p, "quaternion"));
  motion.velocity = Vec3(m, p, "velocity", motion.velocity);
  motion.angular_velocity = Vec3(m, p, "angular_velocity", motion.angular_velocity);
  motion.amplitude = Vec3(m, p, "amplitude", motion.amplitude);
  motion.frequency = Number(m, p, "frequency", motion.frequency);
  motion.phase = Number(m, p, "phase", motion.phase);
  const json& times = Array(m, p, "times", motion.type == sim::MotionType::kWaypoints);
  for (size_t i = 0; i < times.size(); ++i) motion.times.push_back(ParseNumber(times[i], At(Join(p, "times"), i)));
  const json& points = Array(m, p, "points", motion.type == sim::MotionType::kWaypoints);
  for (size_t i = 0; i < points.size(); ++i) motion.points.push_back(ParseVector3(points[i], At(Join(p, "points"), i)));
  if (motion.type == sim::MotionType::kWaypoints && !m.contains("position") && !motion.points.empty()) {
    motion.p0 = motion.points[0];
  }
  return motion;
}

// {type: mesh, file, scale, max_faces, position, quaternion}: the mesh's
// convex hull as a polytope (its body origin at the hull's centroid), and the
// mesh itself for the ground truth.
void ParseMeshPrimitive(const json& e, const std::string& pp, const std::string& base_dir, sim::ObstacleSpec* spec) {
  Keys(e, pp, {"type", "file", "scale", "max_faces", "position", "quaternion"});
  const std::string file = String(e, pp, "file", "");
  if (file.empty()) ThrowInputError<JsonInputError>(Join(pp, "file"), "is required for a mesh (an STL, OBJ or DAE file)");
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  if (const auto it = e.find("scale"); it != e.end()) {
    scale = it->is_number() ? Eigen::Vector3d::Constant(ParseNumber(*it, Join(pp, "scale"))) : ParseVector3(*it, Join(pp, "scale"));
    if (!(scale.minCoeff() > 0)) {
      ThrowInputError<JsonInputError>(Join(pp, "scale"), "must be > 0 (one number or one per axis), got " + FormatVector(scale));
    }
  }
  const int max_faces = Integer(e, pp, "max_faces", kDefaultHullMaxFaces, kMinHullMaxFaces, kMaxHalfspaces);
  TriangleMesh mesh;
  try {
    mesh = LoadMeshFile(Relative(base_dir, file), scale);
  } catch (const std::exception& ex) {
    ThrowInputError<JsonInputError>(Join(pp, "file"), std::string("could not be loaded: ") + ex.what());
  }
  const HullPolytope hull = HullPolytopeOf(mesh.vertices, max_faces, Join(pp, "file") + " vertices");
  auto body = std::make_shared<TriangleMesh>(std::move(mesh));
  for (Eigen::Vector3d& v : body->vertices) v -= hull.p_MC;  // in the polytope's body frame
  json placed = e;
  if (!placed.contains("position")) placed["position"] = json::array({0, 0, 0});
  placed.erase("file");
  placed.erase("scale");
  placed.erase("max_faces");
  placed.erase("type");
  spec->shapes.push_back(hull.shape);
  spec->X_OP.push_back(ParsePose(placed, pp) * Pose(hull.p_MC, Eigen::Matrix3d::Identity()));
  spec->meshes.resize(spec->shapes.size());
  spec->meshes.back() = std::move(body);
}

sim::ObstacleSpec ParseObstacle(const json& o, const std::string& p, const std::string& base_dir) {
  RequireObject(o, p);
  Keys(o, p, {"name", "primitives", "motion"});
  sim::ObstacleSpec spec;
  spec.name = String(o, p, "name", p);
  const json& prims = Array(o, p, "primitives", true);
  for (size_t i = 0; i < prims.size(); ++i) {
    const std::string pp = At(Join(p, "primitives"), i);
    if (prims[i].is_object() && prims[i].value("type", json()) == "mesh") {
      ParseMeshPrimitive(prims[i], pp, base_dir, &spec);
      continue;
    }
    static constexpr std::array<std::string_view, 2> kPose = {"position", "quaternion"};
    spec.shapes.push_back(ParseShape(prims[i], pp, kPose));
    json placed = prims[i];
    if (!placed.contains("position")) placed["position"] = json::array({0, 0, 0});
    spec.X_OP.push_back(ParsePose(placed, pp));
  }
  if (!spec.meshes.empty()) spec.meshes.resize(spec.shapes.size());
  const auto it = o.find("motion");
  if (it == o.end()) ThrowInputError<JsonInputError>(Join(p, "motion"), "is required");
  spec.motion = ParseMotion(*it, Join(p, "motion"));
  return spec;
}

void ParseController(const json& c, sim::ControllerSpec* ctl) {
  const std::string p = "controller";
  Keys(c, p, {"type", "gamma", "beta", "k", "b", "gamma2", "dhdt", "danger", "inflation", "class_k", "rotation", "relaxation_weight", "relaxation", "cull_far_pairs", "escape", "escape_horizon", "escape_steps", "escape_speed", "escape_trust",
              "escape_hysteresis", "escape_max_solves", "circles", "mpc"});
  ctl->type = Enum(c, p, "type", ctl->type);
  ctl->params.gamma = Number(c, p, "gamma", ctl->params.gamma);
  ctl->params.beta = Number(c, p, "beta", ctl->params.beta);
  ctl->params.k = Number(c, p, "k", ctl->params.k);
  ctl->params.b = Number(c, p, "b", ctl->params.b);
  ctl->params.gamma2 = Number(c, p, "gamma2", ctl->params.gamma2);
  ctl->dhdt = Enum(c, p, "dhdt", ctl->dhdt);
  ctl->danger = Enum(c, p, "danger", ctl->danger);
  ctl->inflation = Enum(c, p, "inflation", ctl->inflation);
  ctl->class_k = Enum(c, p, "class_k", ctl->class_k);
  ctl->rotation = Enum(c, p, "rotation", ctl->rotation);
  ctl->relaxation_weight = Number(c, p, "relaxation_weight", ctl->relaxation_weight);
  ctl->relaxation = Enum(c, p, "relaxation", ctl->relaxation);
  ctl->cull_far_pairs = Flag(c, p, "cull_far_pairs", ctl->cull_far_pairs);
  ctl->escape.mode = Enum(c, p, "escape", ctl->escape.mode);
  ctl->escape.horizon = Number(c, p, "escape_horizon", ctl->escape.horizon);
  ctl->escape.steps = Integer(c, p, "escape_steps", ctl->escape.steps, 1, 100);
  ctl->escape.speed = Number(c, p, "escape_speed", ctl->escape.speed);
  ctl->escape.trust = Number(c, p, "escape_trust", ctl->escape.trust);
  ctl->escape.hysteresis = Number(c, p, "escape_hysteresis", ctl->escape.hysteresis);
  ctl->escape.max_solves = Integer(c, p, "escape_max_solves", ctl->escape.max_solves, 1, 100000000);
  const json& circles = Array(c, p, "circles", false);
  for (size_t j = 0; j < circles.size(); ++j) {
    const std::string cp = At(Join(p, "circles"), j);
    RequireObject(circles[j], cp);
    Keys(circles[j], cp, {"radius", "centres"});
    sim::CircleCover cover;
    cover.radius = Number(circles[j], cp, "radius", cover.radius);
    const json& centres = Array(circles[j], cp, "centres", true);
    for (size_t i = 0; i < centres.size(); ++i) cover.centres.push_back(ParseVector3(centres[i], At(Join(cp, "centres"), i)));
    ctl->circles.push_back(cover);
  }
  const json& m = Object(c, p, "mpc");
  const std::string mp = Join(p, "mpc");
  Keys(m, mp, {"horizon", "step", "d_risk", "d_obs", "w_target", "w_effort", "w_avoid"});
  ctl->mpc.horizon = Number(m, mp, "horizon", ctl->mpc.horizon);
  ctl->mpc.step = Number(m, mp, "step", ctl->mpc.step);
  ctl->mpc.d_risk = Number(m, mp, "d_risk", ctl->mpc.d_risk);
  ctl->mpc.d_obs = Number(m, mp, "d_obs", ctl->mpc.d_obs);
  ctl->mpc.w_target = Number(m, mp, "w_target", ctl->mpc.w_target);
  ctl->mpc.w_effort = Number(m, mp, "w_effort", ctl->mpc.w_effort);
  ctl->mpc.w_avoid = Number(m, mp, "w_avoid", ctl->mpc.w_avoid);
}

}  // namespace

void ApplyOverride(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError("--set " + assignment + ": expected path=value, e.g. controller.k=2");
  }
  const std::string path = assignment.substr(0, eq);
  const json value = ParseYamlText(assignment.substr(eq + 1), "--set " + path);
  std::vector<std::string> segs;
  std::stringstream ss(path);
  for (std::string seg; std::getline(ss, seg, '.');) {
    if (seg.empty()) throw ScenarioError("--set " + path + ": empty path segment");
    segs.push_back(seg);
  }
  json* node = &doc;
  std::string walked;
  for (size_t i = 0; i < segs.size(); ++i) {
    const std::string& seg = segs[i];
    const bool last = i + 1 == segs.size();
    walked = walked.empty() ? seg : walked + "." + seg;
    if (node->is_object()) {
      // A missing key is created (a section left to its defaults, or a new
      // field); the strict parser then rejects anything it does not know.
      if (!last && !node->contains(seg)) (*node)[seg] = nlohmann::json::object();
      node = &(*node)[seg];
    } else if (node->is_array()) {
      size_t idx = 0;
      try {
        size_t used = 0;
        idx = std::stoul(seg, &used);
        if (used != seg.size()) throw std::invalid_argument(seg);
      } catch (const std::exception&) {
        throw ScenarioError("--set " + path + ": " + walked + " must be an array index (0.." +
                            std::to_string(node->size()) + "), got \"" + seg + "\"");
      }
      if (idx > node->size() || (!last && idx == node->size())) {
        throw ScenarioError("--set " + path + ": index " + seg + " is out of range (the list has " +
                            std::to_string(node->size()) + " entries)");
      }
      if (idx == node->size()) node->push_back(nullptr);
      node = &(*node)[idx];
    } else {
      throw ScenarioError("--set " + path + ": " + walked.substr(0, walked.rfind('.')) + " is not a mapping or a list");
    }
  }
  *node = value;
}

sim::Scenario ParseScenario(const json& doc, const std::string& base_dir) {
  RequireObject(doc, "scenario");
  Keys(doc, "", {"name", "description", "dt", "plant_substeps", "duration", "seed", "plant", "robot", "reference",
                 "obstacles", "sensor", "estimator", "controller"});
  sim::Scenario s;
  s.name = String(doc, "", "name", "");
  if (s.name.empty()) ThrowInputError<JsonInputError>("name", "is required (a non-empty string)");
  s.description = String(doc, "", "description", "");
  s.dt = Number(doc, "", "dt", s.dt);
  s.plant_substeps = Integer(doc, "", "plant_substeps", s.plant_substeps, 1, 10000);
  s.duration = Number(doc, "", "duration", s.duration);
  if (const auto it = doc.find("seed"); it != doc.end()) {
    if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<long long>() >= 0)) {
      ThrowInputError<JsonInputError>("seed", "must be a non-negative integer, got " + DescribeJson(*it));
    }
    s.seed = it->get<std::uint64_t>();
  }
  const auto robot = doc.find("robot");
  if (robot == doc.end()) ThrowInputError<JsonInputError>("robot", "is required");
  RequireObject(*robot, "robot");
  s.robot_type = Enum(*robot, "robot", "type", s.robot_type);
  if (s.robot_type == sim::RobotType::kArm) {
    ParseArm(*robot, base_dir, &s.arm);
  } else {
    json planar = *robot;
    planar.erase("type");
    ParseRobot(planar, &s.robot);
  }
  s.plant = Enum(doc, "", "plant", s.plant);
  ParseReference(Object(doc, "", "reference"), &s.reference);
  const json& obstacles = Array(doc, "", "obstacles", false);
  for (size_t j = 0; j < obstacles.size(); ++j) s.obstacles.push_back(ParseObstacle(obstacles[j], At("obstacles", j), base_dir));
  const json& sensor = Object(doc, "", "sensor");
  Keys(sensor, "sensor", {"noise_std", "frame", "rotation_noise_std", "rate", "dropouts", "outlier_probability",
                          "outlier_sigma", "delay_ticks"});
  s.sensor.noise_std = Number(sensor, "sensor", "noise_std", s.sensor.noise_std);
  const json& dropouts = Array(sensor, "sensor", "dropouts", false);
  for (size_t i = 0; i < dropouts.size(); ++i) {
    const std::string p = At("sensor.dropouts", i);
    const Eigen::VectorXd v = ParseVectorX(dropouts[i], p);
    if (v.size() != 2) ThrowInputError<JsonInputError>(p, "must be [start, end] (2 entries), got " + std::to_string(v.size()) + " entries");
    s.sensor.dropouts.emplace_back(v[0], v[1]);
  }
  s.sensor.outlier_probability = Number(sensor, "sensor", "outlier_probability", s.sensor.outlier_probability);
  s.sensor.outlier_sigma = Number(sensor, "sensor", "outlier_sigma", s.sensor.outlier_sigma);
  s.sensor.delay_ticks = Integer(sensor, "sensor", "delay_ticks", s.sensor.delay_ticks, 0, 100);
  s.sensor.rotation_noise_std = Number(sensor, "sensor", "rotation_noise_std", s.sensor.rotation_noise_std);
  s.sensor.rate = Number(sensor, "sensor", "rate", s.sensor.rate);
  s.sensor.frame = Enum(sensor, "sensor", "frame", s.sensor.frame);
  const json& est = Object(doc, "", "estimator");
  Keys(est, "estimator", {"type", "process_noise", "angular_process_noise", "initial_velocity_std",
                          "initial_angular_velocity_std", "gate_chi2", "predict_steps"});
  s.estimator.type = Enum(est, "estimator", "type", s.estimator.type);
  s.estimator.angular_process_noise = Number(est, "estimator", "angular_process_noise", s.estimator.angular_process_noise);
  s.estimator.initial_angular_velocity_std =
      Number(est, "estimator", "initial_angular_velocity_std", s.estimator.initial_angular_velocity_std);
  s.estimator.process_noise = Number(est, "estimator", "process_noise", s.estimator.process_noise);
  s.estimator.initial_velocity_std = Number(est, "estimator", "initial_velocity_std", s.estimator.initial_velocity_std);
  s.estimator.gate_chi2 = Number(est, "estimator", "gate_chi2", s.estimator.gate_chi2);
  s.estimator.predict_steps = Integer(est, "estimator", "predict_steps", s.estimator.predict_steps, 0, 100);
  ParseController(Object(doc, "", "controller"), &s.controller);
  sim::CompleteDefaults(&s);  // what the file leaves out takes the struct defaults
  return s;
}

sim::Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides, json* resolved) {
  json doc = LoadYamlFile(file);
  for (const std::string& o : overrides) {
    try {
      ApplyOverride(doc, o);
    } catch (const ScenarioError& e) {
      throw ScenarioError(file + ": " + e.what());
    }
  }
  try {
    const std::string dir = std::filesystem::path(file).parent_path().string();
    sim::Scenario s = ParseScenario(doc, dir);
    sim::Validate(s);
    if (resolved) *resolved = doc;
    return s;
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::invalid_argument& e) {  // JsonInputError and the library's InputError
    throw ScenarioError(file + ": " + e.what());
  }
}

}  // namespace tvcbf::io
