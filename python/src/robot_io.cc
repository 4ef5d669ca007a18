// Robots from URDF (tvcbf/io/urdf_robot.h), mesh files (tvcbf/io/mesh_file.h),
// convex-hull polytopes (tvcbf/hull/convex_hull.h), the one entry point
// load_robot (URDF or robot YAML) and the self-collision pairs of an arm
// (tvcbf/sim/arm_sim.h).

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <utility>

#include "common.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"
#include "tvcbf/hull/convex_hull.h"
#include "tvcbf/io/mesh_file.h"
#include "tvcbf/io/robot_file.h"
#include "tvcbf/io/urdf_robot.h"
#include "tvcbf/sim/arm_sim.h"
#include "tvcbf/sim/scenario.h"

namespace tvcbf::python {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// The file's extension, lower case, without the dot ("" if none).
std::string Extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  return Lower(e);
}

/// True when the file's first non-blank character (after a UTF-8 BOM) is
/// '<': XML (a URDF), not YAML. False when it cannot be read (the loaders
/// then report that).
bool StartsLikeXml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char buf[4096];
  in.read(buf, sizeof buf);
  std::string head(buf, static_cast<size_t>(in.gcount()));
  if (head.rfind("\xEF\xBB\xBF", 0) == 0) head.erase(0, 3);
  const size_t i = head.find_first_not_of(" \t\r\n");
  return i != std::string::npos && head[i] == '<';
}

bool IsUrdfPath(const std::string& path) {
  const std::string ext = Extension(path);
  if (ext == "urdf" || ext == "xacro") return true;
  if (ext == "yaml" || ext == "yml") return false;
  return StartsLikeXml(path);
}

std::string UseLoadRobot(const std::string& path) {
  return path + ": this is a URDF, and load_robot_file reads robot files (YAML: urdf, base_link, tip_link, "
                "primitives); load a URDF with tvcbf.load_robot(\"" +
         path + "\", base_link=..., tip_link=...)";
}

io::UrdfRobotOptions Options(const std::string& base_link, const std::string& tip_link,
                             const std::vector<std::string>& package_dirs, bool fuse_capsules, int hull_max_faces,
                             bool use_ros_package_path) {
  io::UrdfRobotOptions o;
  o.base_link = base_link;
  o.tip_link = tip_link;
  o.package_dirs = package_dirs;
  o.fuse_capsules = fuse_capsules;
  o.hull_max_faces = hull_max_faces;
  o.use_ros_package_path = use_ros_package_path;
  return o;
}

/// (n, 3) row-major array of points.
template <class Scalar, class V>
py::array_t<Scalar> Rows3(const std::vector<V>& v) {
  py::array_t<Scalar> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto out = a.template mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) {
    for (py::ssize_t c = 0; c < 3; ++c) out(static_cast<py::ssize_t>(i), c) = static_cast<Scalar>(v[i][c]);
  }
  return a;
}

std::vector<Eigen::Vector3d> Points(py::handle obj, const std::string& field) {
  const Eigen::MatrixXd P = ToMatrix(obj, field, -1, 3);
  std::vector<Eigen::Vector3d> points(static_cast<size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) points[static_cast<size_t>(i)] = P.row(i).transpose();
  return points;
}

constexpr const char* kUrdfOptionsDoc = R"doc(
Options (io::UrdfRobotOptions):
  base_link: first link of the chain (required unless the URDF is a single
      chain from its root); tip_link: last link ("" : follow the only child
      to a leaf). The chain is the URDF path base_link -> tip_link.
  package_dirs: where package://NAME/... lives (DIR/NAME/...), searched
      before ROS_PACKAGE_PATH (when use_ros_package_path).
  fuse_capsules: a cylinder with a sphere of its radius on each end cap
      becomes one capsule, named after the cylinder.
  hull_max_faces: face budget (6..32) of a mesh's convex-hull polytope; a
      hull with more facets becomes a conservative outer approximation.
Every <collision> of every chain link becomes a primitive (sphere, box,
cylinder, capsule; a mesh: its convex hull as a polytope). Problems raise
InputError (a ValueError) whose message starts with the URDF and names the
link, the <collision> element and the path.
)doc";

}  // namespace

void BindRobotIo(py::module_& m) {
  // ---------------------------------------------------------------- URDF robots
  py::class_<io::CollisionSource> src(m, "CollisionSource", R"doc(
Where one primitive of a URDF robot came from (UrdfRobot.sources, parallel to
model.shapes): the link, the URDF element, and for a mesh the resolved file,
its welded vertex count, the facets of its exact convex hull, whether the
polytope is an outer approximation within hull_max_faces and its Hausdorff
distance to the hull (m; 0 when exact).
)doc");
  src.def_readonly("link", &io::CollisionSource::link, "The link the primitive is attached to.");
  src.def_readonly("element", &io::CollisionSource::element,
                   "\"sphere\", \"box\", \"cylinder\", \"capsule\", \"mesh\" or \"capsule (fused)\".");
  src.def_readonly("file", &io::CollisionSource::file, "Mesh: the resolved mesh file (else \"\").");
  src.def_readonly("mesh_vertices", &io::CollisionSource::mesh_vertices, "Mesh: welded vertices (else 0).");
  src.def_readonly("hull_facets", &io::CollisionSource::hull_facets, "Mesh: facets of the exact hull (else 0).");
  src.def_readonly("approximated", &io::CollisionSource::approximated,
                   "Mesh: True if the polytope is an outer approximation within hull_max_faces.");
  src.def_readonly("hausdorff", &io::CollisionSource::hausdorff,
                   "Mesh: Hausdorff distance polytope -> hull (m; 0 when exact).");
  src.def("__repr__", [](const io::CollisionSource& s) {
    std::string r = "<CollisionSource link=\"" + s.link + "\" element=\"" + s.element + "\"";
    if (!s.file.empty()) {
      r += " file=\"" + s.file + "\" hull_facets=" + std::to_string(s.hull_facets) +
           (s.approximated ? " approximated" : "");
    }
    return r + ">";
  });
  Copyable(src);

  py::class_<io::UrdfRobot> urdf(m, "UrdfRobot", R"doc(
A robot loaded from its URDF by load_urdf_robot: model (RobotModel) and
sources (list[CollisionSource], one per primitive, parallel to model.shapes).
)doc");
  urdf.def_readonly("model", &io::UrdfRobot::model, "The RobotModel (chain + collision primitives).");
  urdf.def_readonly("sources", &io::UrdfRobot::sources, "list[CollisionSource], parallel to model.shapes.");
  urdf.def("__repr__", [](const io::UrdfRobot& r) {
    return "<UrdfRobot nq=" + std::to_string(r.model.chain.nq()) +
           " primitives=" + std::to_string(r.model.num_primitives()) + ">";
  });
  Copyable(urdf);

  m.def(
      "load_urdf_robot",
      [](const std::string& urdf, const std::string& base_link, const std::string& tip_link,
         const std::vector<std::string>& package_dirs, bool fuse_capsules, int hull_max_faces,
         bool use_ros_package_path) {
        return io::LoadUrdfRobot(
            urdf, Options(base_link, tip_link, package_dirs, fuse_capsules, hull_max_faces, use_ros_package_path));
      },
      py::arg("urdf"), py::arg("base_link") = "", py::arg("tip_link") = "",
      py::arg("package_dirs") = std::vector<std::string>{}, py::arg("fuse_capsules") = true,
      py::arg("hull_max_faces") = kDefaultHullMaxFaces, py::arg("use_ros_package_path") = true,
      (std::string("Reads a URDF file and its meshes into a UrdfRobot (model + per-primitive sources).\n") +
       kUrdfOptionsDoc)
          .c_str());

  m.def(
      "parse_urdf_robot",
      [](const std::string& xml, const std::string& base_link, const std::string& tip_link,
         const std::vector<std::string>& package_dirs, bool fuse_capsules, int hull_max_faces,
         bool use_ros_package_path, const std::string& source, const std::string& base_dir) {
        return io::ParseUrdfRobot(
            xml, Options(base_link, tip_link, package_dirs, fuse_capsules, hull_max_faces, use_ros_package_path),
            source, base_dir);
      },
      py::arg("xml"), py::arg("base_link") = "", py::arg("tip_link") = "",
      py::arg("package_dirs") = std::vector<std::string>{}, py::arg("fuse_capsules") = true,
      py::arg("hull_max_faces") = kDefaultHullMaxFaces, py::arg("use_ros_package_path") = true,
      py::arg("source") = "<urdf>", py::arg("base_dir") = ".",
      (std::string("The same as load_urdf_robot from URDF text: relative mesh names resolve against base_dir, "
                   "`source` names the URDF in messages.\n") +
       kUrdfOptionsDoc)
          .c_str());

  m.def(
      "load_robot",
      [](const std::string& path, const std::string& base_link, const std::string& tip_link,
         const std::vector<std::string>& package_dirs, bool fuse_capsules, int hull_max_faces,
         bool use_ros_package_path) -> RobotModel {
        if (IsUrdfPath(path)) {
          return io::LoadUrdfRobot(path, Options(base_link, tip_link, package_dirs, fuse_capsules, hull_max_faces,
                                                 use_ros_package_path))
              .model;
        }
        std::vector<std::string> given;
        if (!base_link.empty()) given.emplace_back("base_link");
        if (!tip_link.empty()) given.emplace_back("tip_link");
        if (!package_dirs.empty()) given.emplace_back("package_dirs");
        if (!fuse_capsules) given.emplace_back("fuse_capsules");
        if (hull_max_faces != kDefaultHullMaxFaces) given.emplace_back("hull_max_faces");
        if (!use_ros_package_path) given.emplace_back("use_ros_package_path");
        if (!given.empty()) {
          std::string names;
          for (size_t i = 0; i < given.size(); ++i) names += (i ? ", " : "") + given[i];
          throw io::RobotFileError(path + ": " + names + (given.size() == 1 ? " applies" : " apply") +
                                   " to URDF files only; a robot file (YAML) names its own urdf, base_link "
                                   "and tip_link");
        }
        return io::LoadRobotFile(path);
      },
      py::arg("path"), py::arg("base_link") = "", py::arg("tip_link") = "",
      py::arg("package_dirs") = std::vector<std::string>{}, py::arg("fuse_capsules") = true,
      py::arg("hull_max_faces") = kDefaultHullMaxFaces, py::arg("use_ros_package_path") = true,
      (std::string(R"doc(Loads a robot into a RobotModel, from either kind of file:

  a URDF (.urdf, .xacro output, or any file whose text starts with '<'):
      the chain base_link -> tip_link and every <collision> of its links
      (load_urdf_robot(...).model; use load_urdf_robot for the per-primitive
      sources);
  a robot file (.yaml / .yml, e.g. models/fr3/collision.yaml): as
      load_robot_file; the URDF options must then keep their defaults (the
      file names its own chain), else RobotFileError.
)doc") + kUrdfOptionsDoc)
          .c_str());

  m.def("load_srdf_disabled_collisions", &io::LoadSrdfDisabledCollisions, py::arg("file"), R"doc(
The <disable_collisions link1 link2/> pairs of an SRDF file (MoveIt's semantic
description) as a list of (link1, link2); for self_collision_pairs(disabled=...).
Bad XML or a pair without both links raises InputError naming the file.
)doc");

  // ---------------------------------------------------------------- robot files (YAML)
  m.def(
      "load_robot_file",
      [](const std::string& path) {
        const std::string ext = Extension(path);
        if (ext == "urdf" || ext == "xacro") throw io::RobotFileError(UseLoadRobot(path));
        try {
          return io::LoadRobotFile(path);
        } catch (const io::RobotFileError&) {
          if (StartsLikeXml(path)) throw io::RobotFileError(UseLoadRobot(path));
          throw;
        }
      },
      py::arg("path"), R"doc(
Reads a robot file (YAML: URDF chain + collision primitives, e.g.
models/fr3/collision.yaml) into a RobotModel. Problems raise RobotFileError
(an InputError) whose message starts with the file and names the field. A
URDF is refused with a message pointing to load_robot, which reads both.
)doc");

  // ---------------------------------------------------------------- meshes and hulls
  m.def(
      "load_mesh",
      [](const std::string& path, ArrayLike scale) {
        const Eigen::Vector3d s = scale.is_none() ? Eigen::Vector3d::Ones() : ToVec3(scale, "scale");
        const io::TriangleMesh mesh = io::LoadMeshFile(path, s);
        return py::make_tuple(Rows3<double>(mesh.vertices), Rows3<std::int64_t>(mesh.triangles));
      },
      py::arg("path"), py::arg("scale") = py::none(), R"doc(
Reads a triangle mesh file (STL ASCII / binary, OBJ, Collada DAE, ... through
assimp) and returns (vertices, triangles): vertices (n, 3) float64 in the
file's frame (node transforms and a DAE's unit applied, no up-axis rotation,
as ROS reads URDF meshes) times scale per axis (default [1, 1, 1]), welded
by exact position; triangles (m, 3) int64 indices into vertices. An
unreadable, unparsable, empty or open (not closed) mesh raises InputError
whose message starts with the file.
)doc");

  py::class_<HullPolytope> hp(m, "HullPolytope", R"doc(
The convex hull of a point set as a polytope primitive (convex_hull_polytope):
shape (a Shape of type "polytope") in its body frame C, whose origin p_MC is
the hull's volume centroid in the points' frame M (C is axis-aligned with M),
hull_facets (facets of the exact hull), approximated (True: a conservative
outer approximation within max_faces) and hausdorff (its distance to the
hull, m; 0 when exact). Place it at X_WM * Pose(p_MC).
)doc");
  hp.def_readonly("shape", &HullPolytope::shape, "The polytope (Shape), in its body frame C.");
  hp.def_property_readonly(
      "p_MC", [](const HullPolytope& h) -> Eigen::Vector3d { return h.p_MC; },
      "Origin of C (the hull's centroid) in the points' frame (3,).");
  hp.def_readonly("hull_facets", &HullPolytope::hull_facets, "Facets of the exact hull.");
  hp.def_readonly("approximated", &HullPolytope::approximated,
                  "True: an outer approximation within max_faces (the exact hull has more facets).");
  hp.def_readonly("hausdorff", &HullPolytope::hausdorff, "Hausdorff distance polytope -> hull (m; 0 when exact).");
  hp.def("__repr__", [](const HullPolytope& h) {
    return "<HullPolytope hull_facets=" + std::to_string(h.hull_facets) +
           (h.approximated ? " approximated hausdorff=" + FormatNumber(h.hausdorff) : std::string(" exact")) + ">";
  });
  Copyable(hp);

  m.def(
      "convex_hull_polytope",
      [](ArrayLike points, int max_faces) { return HullPolytopeOf(Points(points, "points"), max_faces, "points"); },
      py::arg("points"), py::arg("max_faces") = kDefaultHullMaxFaces, R"doc(
The convex hull (qhull, coplanar facets merged) of points (n, 3) as a
HullPolytope with at most max_faces half-spaces (6 <= max_faces <= 32); a
hull with more facets is replaced by a conservative outer approximation
(approximated=True, hausdorff its error). Fewer than 4 points, non-finite or
flat points, or a budget out of range raise InputError naming the field.
)doc");

  // ---------------------------------------------------------------- self-collision pairs
  m.def(
      "self_collision_pairs",
      [](const RobotModel& model, ArrayLike q, double margin,
         const std::vector<std::pair<std::string, std::string>>& disabled) {
        TVCBF_THROW_UNLESS(std::isfinite(margin), "margin", "must be finite, got " + FormatNumber(margin));
        sim::ArmSpec arm;
        arm.model = std::make_shared<const RobotModel>(model);
        arm.qbar = ToVector(q, "q", model.chain.nq());
        arm.self_collision = true;
        arm.self_collision_margin = margin;
        arm.self_collision_disabled = disabled;
        std::vector<std::pair<int, int>> pairs;
        for (const SelfCollisionPair& p : sim::SelfCollisionPairs(arm)) pairs.emplace_back(p.a, p.b);
        return pairs;
      },
      py::arg("model"), py::arg("q"), py::arg("margin") = sim::ArmSpec::kDefaultSelfCollisionMargin,
      py::arg("disabled") = std::vector<std::pair<std::string, std::string>>{}, R"doc(
The self-collision pairs of a robot, as the arm harness chooses them
(sim::SelfCollisionPairs): every pair (a, b), a < b, of primitives whose
links are two or more joints apart, minus the link pairs in `disabled`
(e.g. load_srdf_disabled_collisions(srdf); links not on the chain are
ignored) and the pairs closer than margin
(m, FCL signed distance) at configuration q (nq,). For
SafetyFilterConfig(self_pairs=...).
)doc");
}

}  // namespace tvcbf::python
