#include "tvcbf/io/urdf_robot.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <Eigen/Geometry>
#include <tinyxml2.h>

#include "tvcbf/common/format.h"
#include "tvcbf/io/mesh_file.h"
#include "tvcbf/io/urdf_loader.h"

namespace tvcbf::io {
namespace {

namespace fs = std::filesystem;

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

// A URDF <collision>, parsed.
struct RawCollision {
  std::string name;     // attribute, may be empty
  int index = 0;        // among the link's <collision> elements
  Pose X_LG;            // <origin>
  std::string type;     // sphere, box, cylinder, capsule, mesh
  double radius = 0, length = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Zero(), scale = Eigen::Vector3d::Ones();
  std::string filename;
  std::string where;    // "FILE: link "L" <collision> k ("name")"
};

// "a b c" -> 3 finite numbers.
std::optional<Eigen::Vector3d> ParseTriple(const char* text) {
  if (text == nullptr) return std::nullopt;
  std::istringstream in(text);
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    std::string tok;
    if (!(in >> tok)) return std::nullopt;
    char* end = nullptr;
    v[i] = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(v[i])) return std::nullopt;
  }
  std::string rest;
  if (in >> rest) return std::nullopt;
  return v;
}

double RequirePositive(const tinyxml2::XMLElement* e, const char* attr, const std::string& where) {
  const char* text = e->Attribute(attr);
  const std::string field = where + ": " + e->Name() + " " + attr;
  if (text == nullptr) throw UrdfError(field + " is required");
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || !(v > 0)) {
    throw UrdfError(field + " must be a finite number > 0, got " + Quoted(text));
  }
  return v;
}

Eigen::Matrix3d RpyToRotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Body x of a tvcbf cylinder / capsule along the URDF geometry's z axis.
// Ry(-pi/2), built from the quaternion [cos(-pi/4), 0, sin(-pi/4), 0] as a
// robot file writes it (models/fr3/collision.yaml), so that both give the
// same bits.
Eigen::Matrix3d XToZ() {
  static const Eigen::Matrix3d R =
      Pose::FromPositionQuaternion(Eigen::Vector3d::Zero(), Eigen::Vector4d(0.7071067811865476, 0, -0.7071067811865476, 0))
          .rotation();
  return R;
}

RawCollision ParseCollision(const tinyxml2::XMLElement* c, const std::string& link, int index, const std::string& source) {
  RawCollision r;
  r.index = index;
  if (const char* n = c->Attribute("name")) r.name = n;
  r.where = source + ": link " + Quoted(link) + " <collision> " + std::to_string(index) +
            (r.name.empty() ? "" : " (" + Quoted(r.name) + ")");
  if (const tinyxml2::XMLElement* o = c->FirstChildElement("origin")) {
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
    if (const char* t = o->Attribute("xyz")) {
      const auto v = ParseTriple(t);
      if (!v) throw UrdfError(r.where + ": origin xyz must be 3 finite numbers, got " + Quoted(t));
      xyz = *v;
    }
    if (const char* t = o->Attribute("rpy")) {
      const auto v = ParseTriple(t);
      if (!v) throw UrdfError(r.where + ": origin rpy must be 3 finite numbers, got " + Quoted(t));
      rpy = *v;
    }
    r.X_LG = Pose(xyz, RpyToRotation(rpy));
  }
  const tinyxml2::XMLElement* g = c->FirstChildElement("geometry");
  if (g == nullptr) throw UrdfError(r.where + ": <geometry> is required");
  const tinyxml2::XMLElement* shape = g->FirstChildElement();
  if (shape == nullptr) throw UrdfError(r.where + ": <geometry> is empty (expected sphere, box, cylinder, capsule or mesh)");
  if (shape->NextSiblingElement() != nullptr) {
    throw UrdfError(r.where + ": <geometry> must hold one shape, got <" + shape->Name() + "> and <" +
                    shape->NextSiblingElement()->Name() + ">");
  }
  r.type = shape->Name();
  if (r.type == "sphere") {
    r.radius = RequirePositive(shape, "radius", r.where);
  } else if (r.type == "cylinder" || r.type == "capsule") {
    r.radius = RequirePositive(shape, "radius", r.where);
    r.length = RequirePositive(shape, "length", r.where);
  } else if (r.type == "box") {
    const char* t = shape->Attribute("size");
    if (t == nullptr) throw UrdfError(r.where + ": box size is required");
    const auto v = ParseTriple(t);
    if (!v || !(v->minCoeff() > 0)) throw UrdfError(r.where + ": box size must be 3 finite numbers > 0, got " + Quoted(t));
    r.size = *v;
  } else if (r.type == "mesh") {
    const char* f = shape->Attribute("filename");
    if (f == nullptr || *f == '\0') throw UrdfError(r.where + ": mesh filename is required");
    r.filename = f;
    if (const char* t = shape->Attribute("scale")) {
      const auto v = ParseTriple(t);
      if (!v || !(v->minCoeff() > 0)) throw UrdfError(r.where + ": mesh scale must be 3 finite numbers > 0, got " + Quoted(t));
      r.scale = *v;
    }
  } else {
    throw UrdfError(r.where + ": unknown geometry <" + r.type + "> (expected sphere, box, cylinder, capsule or mesh)");
  }
  return r;
}

bool Near(double a, double b, double scale) { return std::abs(a - b) <= 1e-9 * std::max(1.0, scale); }

}  // namespace

std::string ResolveMeshPath(const std::string& filename, const UrdfRobotOptions& options, const std::string& base_dir,
                            const std::string& where) {
  static const std::string kPackage = "package://", kFile = "file://";
  std::error_code ec;
  if (filename.rfind(kPackage, 0) == 0) {
    const std::string rest = filename.substr(kPackage.size());
    const size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) {
      throw UrdfError(where + ": mesh " + Quoted(filename) + " must be package://NAME/path");
    }
    std::vector<std::string> dirs = options.package_dirs;
    if (options.use_ros_package_path) {
      if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
        std::string s(env);
        size_t start = 0;
        while (start <= s.size()) {
          const size_t colon = s.find(':', start);
          const std::string d = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
          if (!d.empty()) dirs.push_back(d);
          if (colon == std::string::npos) break;
          start = colon + 1;
        }
      }
    }
    std::string tried;
    for (const std::string& d : dirs) {
      const fs::path p = fs::path(d) / rest;
      if (fs::is_regular_file(p, ec)) return p.lexically_normal().string();
      tried += (tried.empty() ? "" : ", ") + p.string();
    }
    throw UrdfError(where + ": mesh " + Quoted(filename) + " resolves nowhere (looked in: " +
                    (tried.empty() ? std::string("no package_dirs and no ROS_PACKAGE_PATH") : tried) + ")");
  }
  fs::path p;
  if (filename.rfind(kFile, 0) == 0) {
    p = filename.substr(kFile.size());
  } else {
    p = filename;
    if (p.is_relative()) p = fs::path(base_dir) / p;
  }
  p = p.lexically_normal();
  if (!fs::is_regular_file(p, ec)) throw UrdfError(where + ": mesh " + Quoted(filename) + " not found (" + p.string() + ")");
  return p.string();
}

UrdfRobot ParseUrdfRobot(const std::string& xml, const UrdfRobotOptions& options, const std::string& source,
                         const std::string& base_dir) {
  if (options.hull_max_faces < kMinHullMaxFaces || options.hull_max_faces > kMaxHalfspaces) {
    throw UrdfError(source + ": hull_max_faces must be between " + std::to_string(kMinHullMaxFaces) + " and " +
                    std::to_string(kMaxHalfspaces) + ", got " + std::to_string(options.hull_max_faces));
  }
  // The collision elements are read here (urdfdom knows no <capsule>); the
  // rest of the document, without them, goes to the chain loader.
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw UrdfError(source + ": not a valid URDF: XML error: " + (doc.ErrorStr() ? doc.ErrorStr() : "?"));
  }
  std::map<std::string, std::vector<RawCollision>> collisions;
  if (tinyxml2::XMLElement* robot = doc.FirstChildElement("robot")) {
    for (tinyxml2::XMLElement* link = robot->FirstChildElement("link"); link != nullptr;
         link = link->NextSiblingElement("link")) {
      const char* name = link->Attribute("name");
      if (name == nullptr) continue;  // urdfdom reports it
      int k = 0;
      std::vector<tinyxml2::XMLElement*> drop;
      for (tinyxml2::XMLElement* c = link->FirstChildElement("collision"); c != nullptr;
           c = c->NextSiblingElement("collision")) {
        collisions[name].push_back(ParseCollision(c, name, k++, source));
        drop.push_back(c);
      }
      for (tinyxml2::XMLElement* c : drop) link->DeleteChild(c);
    }
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  UrdfRobot out;
  out.model = RobotModel(ChainFromUrdfString(printer.CStr(), options.base_link, options.tip_link, source));
  const ChainModel& chain = out.model.chain;

  for (int f = 0; f < chain.num_frames(); ++f) {
    const std::string& link = chain.frame(f).name;
    const auto it = collisions.find(link);
    if (it == collisions.end()) continue;
    std::vector<RawCollision>& raw = it->second;
    std::vector<char> used(raw.size(), 0);
    // Capsule fusion: a cylinder with a sphere of its radius on each end cap.
    std::vector<std::pair<int, int>> caps(raw.size(), {-1, -1});
    if (options.fuse_capsules) {
      for (size_t c = 0; c < raw.size(); ++c) {
        if (raw[c].type != "cylinder") continue;
        const RawCollision& cy = raw[c];
        const double r = cy.radius, L = cy.length;
        const Eigen::Vector3d axis = cy.X_LG.rotation().col(2);
        int end[2] = {-1, -1};
        for (int e = 0; e < 2; ++e) {
          const Eigen::Vector3d centre = cy.X_LG.translation() + (e == 0 ? -0.5 : 0.5) * L * axis;
          for (size_t s = 0; s < raw.size(); ++s) {
            if (used[s] || raw[s].type != "sphere" || !Near(raw[s].radius, r, r)) continue;
            if (static_cast<int>(s) == end[0]) continue;
            if ((raw[s].X_LG.translation() - centre).norm() <= 1e-9 * std::max(1.0, L)) {
              end[e] = static_cast<int>(s);
              break;
            }
          }
        }
        if (end[0] >= 0 && end[1] >= 0) {
          caps[c] = {end[0], end[1]};
          used[end[0]] = used[end[1]] = 1;
        }
      }
    }
    for (size_t c = 0; c < raw.size(); ++c) {
      if (used[c]) continue;
      const RawCollision& r = raw[c];
      const std::string name = r.name.empty() ? link + "_" + std::to_string(r.index) : r.name;
      CollisionSource src;
      src.link = link;
      src.element = r.type;
      try {
        if (r.type == "sphere") {
          out.model.AddPrimitive(Shape::Sphere(r.radius), f, r.X_LG, name);
        } else if (r.type == "box") {
          out.model.AddPrimitive(Shape::Box(r.size), f, r.X_LG, name);
        } else if (r.type == "cylinder" || r.type == "capsule") {
          const bool fused = caps[c].first >= 0;
          const Pose X_LP(r.X_LG.translation(), r.X_LG.rotation() * XToZ());
          if (r.type == "cylinder" && !fused) {
            out.model.AddPrimitive(Shape::Cylinder(r.radius, r.length), f, X_LP, name);
          } else {
            out.model.AddPrimitive(Shape::Capsule(r.radius, r.length), f, X_LP, name);
          }
          if (fused) src.element = "capsule (fused)";
        } else {  // mesh
          src.file = ResolveMeshPath(r.filename, options, base_dir, r.where);
          TriangleMesh mesh;
          try {
            mesh = LoadMeshFile(src.file, r.scale);
          } catch (const MeshError& e) {
            throw UrdfError(r.where + ": mesh " + Quoted(r.filename) + ": " + e.what());
          }
          const HullPolytope hp = HullPolytopeOf(mesh.vertices, options.hull_max_faces, "mesh vertices");
          src.mesh_vertices = static_cast<int>(mesh.vertices.size());
          src.hull_facets = hp.hull_facets;
          src.approximated = hp.approximated;
          src.hausdorff = hp.hausdorff;
          out.model.AddPrimitive(hp.shape, f, r.X_LG * Pose(hp.p_MC, Eigen::Matrix3d::Identity()), name);
        }
      } catch (const UrdfError&) {
        throw;
      } catch (const std::invalid_argument& e) {
        throw UrdfError(r.where + ": " + e.what());
      }
      out.sources.push_back(std::move(src));
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> LoadSrdfDisabledCollisions(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw UrdfError(file + ": no such file");
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) {
    throw UrdfError(file + ": not a readable SRDF: " + (doc.ErrorStr() ? doc.ErrorStr() : "?"));
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw UrdfError(file + ": not an SRDF (no <robot> element)");
  std::vector<std::pair<std::string, std::string>> pairs;
  int k = 0;
  for (const tinyxml2::XMLElement* d = robot->FirstChildElement("disable_collisions"); d != nullptr;
       d = d->NextSiblingElement("disable_collisions"), ++k) {
    const char* a = d->Attribute("link1");
    const char* b = d->Attribute("link2");
    if (a == nullptr || b == nullptr || *a == '\0' || *b == '\0') {
      throw UrdfError(file + ": <disable_collisions> " + std::to_string(k) + " must name link1 and link2");
    }
    pairs.emplace_back(a, b);
  }
  return pairs;
}

UrdfRobot LoadUrdfRobot(const std::string& file, const UrdfRobotOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UrdfError(file + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw UrdfError(file + ": cannot read the file");
  return ParseUrdfRobot(ss.str(), options, file, fs::path(file).parent_path().string());
}

}  // namespace tvcbf::io
