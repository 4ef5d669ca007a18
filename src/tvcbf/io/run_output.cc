#include "tvcbf/io/run_output.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "tvcbf/io/yaml.h"

namespace tvcbf::io {
namespace {

using nlohmann::ordered_json;

// A number for JSON: nlohmann writes non-finite values as null.
ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json Vec(const Eigen::Vector3d& v) { return ordered_json::array({Num(v.x()), Num(v.y()), Num(v.z())}); }

// The xy silhouette of a primitive placed at (p, R) in its parent frame.
ordered_json Outline(const Shape& shape, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  ordered_json pts = ordered_json::array();
  constexpr int kN = 96;
  for (int i = 0; i < kN; ++i) {
    const double a = 2 * std::numbers::pi * i / kN;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    const Eigen::Vector3d x = p + R * shape.Support(R.transpose() * n);
    pts.push_back(ordered_json::array({Num(x.x()), Num(x.y())}));
  }
  return pts;
}

}  // namespace

void WriteJson(const ordered_json& j, const std::filesystem::path& file) {
  std::ofstream out(file);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

ordered_json SummaryToJson(const sim::RunSummary& s, const std::string& description) {
  ordered_json j;
  j["scenario"] = s.scenario;
  j["description"] = description;
  j["controller"] = s.controller;
  j["seed"] = s.seed;
  j["collided"] = s.collided;
  j["first_collision_time"] = s.first_collision_time >= 0 ? Num(s.first_collision_time) : ordered_json(nullptr);
  j["min_distance"] = Num(s.min_distance);
  j["min_h_true"] = Num(s.min_h_true);
  j["min_h_true_time"] = Num(s.min_h_true_time);
  j["goal_reached"] = s.goal_reached;
  j["time_to_goal"] = s.time_to_goal >= 0 ? Num(s.time_to_goal) : ordered_json(nullptr);
  j["max_abs_y"] = Num(s.max_abs_y);
  j["final_position"] = Vec(s.final_position);
  j["step_time_us"] = {{"median", Num(s.step_time_us.median)}, {"p99", Num(s.step_time_us.p99)},
                       {"max", Num(s.step_time_us.max)}};
  j["qp_status_counts"] = ordered_json::object();
  for (const auto& [k, v] : s.qp_status_counts) j["qp_status_counts"][k] = v;
  j["status_counts"] = ordered_json::object();
  for (const auto& [k, v] : s.status_counts) j["status_counts"][k] = v;
  j["max_slack"] = Num(s.max_slack);
  j["escaped_ticks"] = s.escaped_ticks;
  j["ticks"] = s.ticks;
  j["unsafe_tick_fraction"] = Num(s.unsafe_tick_fraction);
  j["measurement_counts"] = ordered_json::object();
  for (const auto& [k, v] : s.measurement_counts) j["measurement_counts"][k] = v;
  j["max_position_error"] = Num(s.max_position_error);
  j["mahalanobis_coverage"] = s.mahalanobis_coverage >= 0 ? Num(s.mahalanobis_coverage) : ordered_json(nullptr);
  if (s.max_hull_gap) j["max_hull_gap"] = Num(*s.max_hull_gap);
  if (s.arm) {
    j["max_joint_deviation"] = Num(s.arm->max_joint_deviation);
    j["min_h_true_per_primitive"] = ordered_json::object();
    for (const auto& [k, v] : s.arm->min_h_true_per_primitive) j["min_h_true_per_primitive"][k] = Num(v);
    j["self_pairs"] = s.arm->self_pairs;
    if (s.arm->self_pairs > 0) {
      j["min_h_self"] = Num(s.arm->min_h_self);
      j["min_self_distance"] = Num(s.arm->min_self_distance);
      j["min_self_pair"] = s.arm->min_self_pair;
    }
    j["min_distance_per_obstacle"] = ordered_json::object();
    for (const auto& [k, v] : s.arm->min_distance_per_obstacle) j["min_distance_per_obstacle"][k] = Num(v);
  }
  return j;
}

namespace {

// A primitive's parameters for 3D drawing (shape_json keys).
ordered_json ShapeParams(const Shape& sh) {
  ordered_json p;
  p["type"] = std::string(sh.type_name());
  switch (sh.type()) {
    case ShapeType::kSphere: p["radius"] = sh.radius(); break;
    case ShapeType::kCapsule:
    case ShapeType::kCylinder:
      p["radius"] = sh.radius();
      p["length"] = sh.length();
      break;
    case ShapeType::kBox: p["size"] = Vec(2.0 * sh.half_size()); break;
    case ShapeType::kCone:
      p["height"] = sh.height();
      p["half_angle"] = sh.half_angle();
      break;
    case ShapeType::kEllipsoid: {
      ordered_json P = ordered_json::array();
      for (int r = 0; r < 3; ++r) P.push_back(Vec(sh.P().row(r).transpose()));
      p["P"] = P;
      break;
    }
    case ShapeType::kPolytope: {  // A x <= b (mesh hulls included); the viewer and plot_arm.py draw it exactly
      ordered_json A = ordered_json::array(), b = ordered_json::array();
      for (int i = 0; i < sh.num_halfspaces(); ++i) {
        A.push_back(Vec(sh.normals()[i]));
        b.push_back(Num(sh.offsets()[i]));
      }
      p["A"] = A;
      p["b"] = b;
      break;
    }
    default: break;
  }
  // Every shape: its vertices-free description by the support function in
  // 26 directions (for a rough hull of any primitive).
  ordered_json hull = ordered_json::array();
  for (int a = -1; a <= 1; ++a) {
    for (int b = -1; b <= 1; ++b) {
      for (int c = -1; c <= 1; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        hull.push_back(Vec(sh.Support(Eigen::Vector3d(a, b, c).normalized())));
      }
    }
  }
  p["support_points"] = hull;
  return p;
}

// geometry.json without the obstacles, pairs and h_ctrl (which Finish adds).
ordered_json Header(const sim::Scenario& s, ordered_json goal) {
  ordered_json g;
  g["scenario"] = s.name;
  g["controller"] = sim::ControllerName(s.controller);
  g["dt"] = s.dt;
  g["goal"] = std::move(goal);
  return g;
}

// The robot's primitives of an arm: parameters, name and link.
ordered_json ArmRobot(const sim::Scenario& s) {
  ordered_json robot;
  robot["type"] = "arm";
  robot["model"] = s.arm.model_file;
  robot["primitives"] = ordered_json::array();
  const RobotModel& m = *s.arm.model;
  for (int i = 0; i < m.num_primitives(); ++i) {
    ordered_json p = ShapeParams(m.shapes[i]);
    p["name"] = m.attachments[i].name.empty() ? "r" + std::to_string(i) : m.attachments[i].name;
    p["link"] = m.chain.frame(m.attachments[i].frame).name;
    robot["primitives"].push_back(p);
  }
  return robot;
}

// The planar robot's primitives as outlines.
ordered_json PlanarRobot(const sim::Scenario& s) {
  ordered_json robot;
  robot["type"] = "planar";
  robot["start"] = Vec(s.robot.start);
  robot["primitives"] = ordered_json::array();
  for (size_t i = 0; i < s.robot.shapes.size(); ++i) {
    const Eigen::Vector3d off = s.robot.offsets.empty() ? Eigen::Vector3d::Zero() : s.robot.offsets[i];
    robot["primitives"].push_back({{"type", std::string(s.robot.shapes[i].type_name())},
                                   {"outline_xy", Outline(s.robot.shapes[i], off, Eigen::Matrix3d::Identity())}});
  }
  return robot;
}

}  // namespace

ordered_json GeometryToJson(const sim::Scenario& s, const sim::RunLog& log) {
  const bool arm = s.robot_type == sim::RobotType::kArm;
  ordered_json g = Header(s, !arm && s.reference.type == sim::ReferenceType::kGoal ? Vec(s.reference.goal)
                                                                                    : ordered_json(nullptr));
  g["robot"] = arm ? ArmRobot(s) : PlanarRobot(s);
  g["obstacles"] = ordered_json::array();
  for (const sim::ObstacleSpec& o : s.obstacles) {
    ordered_json prims = ordered_json::array();
    for (size_t l = 0; l < o.shapes.size(); ++l) {
      const Pose X = o.X_OP.empty() ? Pose() : o.X_OP[l];
      if (arm) {  // parameters and pose, for the 3D replay
        ordered_json p = ShapeParams(o.shapes[l]);
        const Eigen::Quaterniond q(X.rotation());
        p["position"] = Vec(X.translation());
        p["quaternion"] = ordered_json::array({q.w(), q.x(), q.y(), q.z()});
        prims.push_back(p);
      } else {  // outlines, for the planar plots
        prims.push_back({{"type", std::string(o.shapes[l].type_name())},
                         {"outline_xy", Outline(o.shapes[l], X.translation(), X.rotation())}});
      }
    }
    g["obstacles"].push_back({{"name", o.name}, {"static", sim::IsStatic(o.motion)}, {"primitives", prims}});
  }
  g["pairs"] = sim::PairNames(s);
  // A readable label per pair, parallel to "pairs": "<robot primitive> x <obstacle>[ p<l>]".
  ordered_json labels = ordered_json::array();
  const size_t num_robot = arm ? static_cast<size_t>(s.arm.model->num_primitives()) : s.robot.shapes.size();
  for (size_t i = 0; i < num_robot; ++i) {
    std::string r = "r" + std::to_string(i);
    if (arm && !s.arm.model->attachments[i].name.empty()) r = s.arm.model->attachments[i].name;
    if (!arm && num_robot == 1) r = "robot";
    for (const sim::ObstacleSpec& o : s.obstacles) {
      for (size_t l = 0; l < o.shapes.size(); ++l) {
        labels.push_back(r + " x " + o.name + (o.shapes.size() > 1 ? " p" + std::to_string(l) : std::string()));
      }
    }
  }
  g["pair_labels"] = labels;
  ordered_json hc = ordered_json::array();
  for (const auto& c : log.columns) {
    if (c.rfind("h_ctrl_", 0) == 0) hc.push_back(c.substr(7));
  }
  g["h_ctrl"] = hc;
  return g;
}

void WriteLogCsv(const sim::RunLog& log, const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + file);
  for (const auto& c : log.columns) std::fprintf(f, "%s,", c.c_str());
  std::fprintf(f, "qp_status,status\n");
  const size_t nc = log.columns.size();
  for (int r = 0; r < log.rows(); ++r) {
    for (size_t c = 0; c < nc; ++c) {
      const double v = log.data[r * nc + c];
      if (std::isnan(v)) {
        std::fputs("nan,", f);
      } else {
        std::fprintf(f, "%.9g,", v);
      }
    }
    std::fprintf(f, "%s,%s\n", log.qp_status[r].c_str(), log.status[r].c_str());
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + file);
}

void WriteRunOutputs(const std::filesystem::path& dir, const sim::Scenario& scenario, const sim::RunResult& result,
                     const nlohmann::json& resolved) {
  WriteLogCsv(result.log, (dir / "log.csv").string());
  WriteJson(SummaryToJson(result.summary, scenario.description), dir / "summary.json");
  WriteJson(GeometryToJson(scenario, result.log), dir / "geometry.json");
  std::ofstream sy(dir / "scenario.yaml");
  sy << ToYaml(resolved) << "\n";
  if (!sy) throw std::runtime_error("cannot write " + (dir / "scenario.yaml").string());
}

}  // namespace tvcbf::io
