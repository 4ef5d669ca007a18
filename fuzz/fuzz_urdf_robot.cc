// libFuzzer target: URDF collision geometry and collision meshes (issue 7).
//
// The first byte selects the mode:
//
//   'M' (mesh mode):  'M' FORMAT FACES SCALE MESH-BYTES...
//       io::ParseMeshBytes(MESH-BYTES, hint, ...) with hint = "stl", "obj" or
//       "dae" (FORMAT % 3) and the scale kScales[SCALE % 8]; when it returns a
//       mesh, tvcbf::HullPolytopeOf(mesh.vertices, 6 + FACES % 27).
//       Skipped (return -1): an OBJ with an mtllib line (assimp opens that
//       file, or parses the OBJ as its own MTL; ObjNamesMaterialLibrary) and
//       a DAE that may hit one of assimp 5.2.5's known COLLADA traps
//       (DaeMayTrapAssimp).
//   anything else (URDF mode):  URDF-TEXT [ '\0' BASE-LINK [ '\0' TIP-LINK [ '\0' OPTIONS ] ] ]
//       io::ParseUrdfRobot(URDF-TEXT, options, "fuzz.urdf", MeshDir()). The
//       text runs to the first NUL (so a URDF file as it is is an input);
//       after it, the base and tip link names (empty: the defaults) and
//       options: OPTIONS[0] gives hull_max_faces = 6 + OPTIONS[0] % 27
//       (default 32), bit 0 of OPTIONS[1] set turns capsule fusion off.
//
// At startup a temporary directory (MeshDir(), removed at exit) receives fixed
// meshes for the URDF's <mesh filename> to name: cube.obj (tests/meshes/),
// cube.stl (the same cube as binary STL), cube_ascii.stl, cube_cm.dae,
// open_box.obj (not closed: the error path) and meshes/wrist3.stl
// (models/ur5e/, which ur5e.urdf names relative to itself). It is also the
// only package directory: package://meshes/wrist3.stl resolves;
// ROS_PACKAGE_PATH is not used. An input one of whose filename attributes
// resolves outside MeshDir() is skipped (return -1), so the fuzzer never makes
// the loader read files of the machine (or /dev/stdin and the like).
//
// Input errors (tvcbf::InputError and every std::invalid_argument: UrdfError,
// MeshError, the hull's) are the documented outcome of bad input and are
// ignored. Findings (abort()): any other exception, a crash, a sanitizer
// report, a timeout, and results that break the headers' contracts:
//   * a mesh with no triangles, a vertex that is not finite, a triangle
//     index out of range or repeated, or an edge not shared by exactly two
//     triangles (ParseMeshBytes promises a closed mesh);
//   * a hull polytope with a non-finite normal, offset, vertex, p_MC or
//     Hausdorff distance, more half-spaces than max_faces, a mesh vertex
//     outside a half-space (n . (v - p_MC) <= b within 1e-6 of the mesh
//     size), or a polytope vertex outside the mesh's bounding box (same
//     tolerance);
//   * a URDF robot whose shapes and sources are not parallel, a shape with a
//     non-finite parameter or bounding radius, an attachment pose that is not
//     finite or not a rotation.
// Set TVCBF_FUZZ_PRINT=1 to print what an input decodes to and its outcome.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include <cxxabi.h>
#include <signal.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <Eigen/Core>

#include "tvcbf/hull/convex_hull.h"
#include "tvcbf/io/mesh_file.h"
#include "tvcbf/io/urdf_robot.h"

namespace {

namespace fs = std::filesystem;

bool Print() {
  static const bool print = std::getenv("TVCBF_FUZZ_PRINT") != nullptr;
  return print;
}

[[noreturn]] void Finding(const std::string& what, const std::exception* e = nullptr) {
  std::string type;
  if (e != nullptr) {
    int status = 0;
    char* name = abi::__cxa_demangle(typeid(*e).name(), nullptr, nullptr, &status);
    type = std::string(" (") + (status == 0 && name ? name : typeid(*e).name()) + "): " + e->what();
    std::free(name);
  }
  std::fprintf(stderr, "fuzz_urdf_robot: %s%s\n", what.c_str(), type.c_str());
  std::abort();
}

// tests/meshes/cube.obj.
constexpr const char kCubeObj[] =
    "# unit cube [0,1]^3 (tvcbf test fixture)\n"
    "v 0 0 0\nv 0 0 1\nv 0 1 0\nv 0 1 1\nv 1 0 0\nv 1 0 1\nv 1 1 0\nv 1 1 1\n"
    "f 1 3 7 5\nf 2 6 8 4\nf 1 5 6 2\nf 3 4 8 7\nf 1 2 4 3\nf 5 7 8 6\n";

tvcbf::io::TriangleMesh Cube() {
  tvcbf::io::TriangleMesh m;
  for (int k = 0; k < 8; ++k) m.vertices.emplace_back(double(k >> 2 & 1), double(k >> 1 & 1), double(k & 1));
  // The OBJ's quads (1-based there), split into triangles.
  const int quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

void WriteFile(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) Finding("cannot write " + p.string());
}

// The repository's file, or `fallback` when it cannot be read.
std::string RepoFile(const std::string& rel, const std::string& fallback) {
  std::ifstream in(TVCBF_SOURCE_DIR "/" + rel, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz_urdf_robot: %s/%s not readable, using a cube instead\n", TVCBF_SOURCE_DIR, rel.c_str());
    return fallback;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The temporary mesh directory $TMPDIR/fuzz_urdf_robot.PID, made once and
// removed at exit. A crashing run (abort, sanitizer report, timeout) skips
// the atexit handlers, so the directories of processes that no longer exist
// are removed here first.
// (Never destroyed: the atexit handler that removes it runs after the static destructors.)
const fs::path& MeshDir() {
  static const fs::path& dir = *new fs::path([] {
    const char* tmp = std::getenv("TMPDIR");
    const fs::path base = fs::canonical(tmp && *tmp ? tmp : "/tmp");
    const std::string prefix = "fuzz_urdf_robot.";
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(base, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) continue;
      const std::string digits = name.substr(prefix.size());
      if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
      const pid_t pid = static_cast<pid_t>(std::stoll(digits));
      if (pid == getpid() || (kill(pid, 0) != 0 && errno == ESRCH)) fs::remove_all(e.path(), ec);
    }
    const fs::path d = base / (prefix + std::to_string(getpid()));
    if (!fs::create_directory(d, ec)) Finding("cannot create " + d.string() + ": " + ec.message());
    const std::string stl = tvcbf::io::ToBinaryStl(Cube());
    WriteFile(d / "cube.obj", kCubeObj);
    WriteFile(d / "cube.stl", stl);
    WriteFile(d / "cube_ascii.stl", RepoFile("tests/meshes/cube_ascii.stl", stl));
    WriteFile(d / "cube_cm.dae", RepoFile("tests/meshes/cube_cm.dae", stl));
    WriteFile(d / "open_box.obj", RepoFile("tests/meshes/open_box.obj", kCubeObj));
    WriteFile(d / "meshes" / "wrist3.stl", RepoFile("models/ur5e/meshes/wrist3.stl", stl));
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(MeshDir(), ec);
    });
    return d;
  }());
  return dir;
}

bool Inside(const fs::path& p, const fs::path& dir) {
  const fs::path rel = p.lexically_relative(dir);
  return !rel.empty() && *rel.begin() != "..";
}

// True if every filename attribute anywhere in the document (a superset of
// the <mesh filename> the loader reads) that resolves at all resolves inside
// the mesh directory. The document is parsed as ParseUrdfRobot parses it.
bool FilesInsideMeshDir(const std::string& xml, const tvcbf::io::UrdfRobotOptions& options) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) return true;  // the loader rejects it first
  std::vector<const tinyxml2::XMLElement*> stack;
  for (const tinyxml2::XMLElement* e = doc.FirstChildElement(); e != nullptr; e = e->NextSiblingElement())
    stack.push_back(e);
  while (!stack.empty()) {
    const tinyxml2::XMLElement* e = stack.back();
    stack.pop_back();
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
      if (std::string_view(a->Name()) != "filename") continue;
      std::string resolved;
      try {
        resolved = tvcbf::io::ResolveMeshPath(a->Value(), options, MeshDir().string(), "fuzz");
      } catch (const std::invalid_argument&) {
        continue;  // resolves nowhere: the loader throws UrdfError
      }
      std::error_code ec;
      const fs::path canonical = fs::weakly_canonical(resolved, ec);
      if (ec || !Inside(canonical, MeshDir())) return false;
    }
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement())
      stack.push_back(c);
  }
  return true;
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// The contracts of a shape the loader or the hull made.
void CheckShape(const tvcbf::Shape& s, const std::string& what) {
  const double params[] = {s.radius(), s.length(), s.height(), s.half_angle(), s.bounding_radius()};
  for (double p : params) {
    if (!std::isfinite(p)) Finding(what + ": a shape parameter or the bounding radius is not finite");
  }
  if (!(s.bounding_radius() > 0)) Finding(what + ": bounding radius " + std::to_string(s.bounding_radius()) + " <= 0");
  if (!s.half_size().allFinite()) Finding(what + ": box half size not finite");
  if (s.normals().size() != s.offsets().size()) Finding(what + ": normals and offsets differ in number");
  for (size_t i = 0; i < s.normals().size(); ++i) {
    if (!Finite(s.normals()[i]) || !std::isfinite(s.offsets()[i]))
      Finding(what + ": half-space " + std::to_string(i) + " not finite");
  }
  for (const auto& v : s.vertices()) {
    if (!Finite(v)) Finding(what + ": a vertex is not finite");
  }
  if (s.type() == tvcbf::ShapeType::kPolytope && s.vertices().size() < 4)
    Finding(what + ": polytope with < 4 vertices");
}

// ---- mesh mode ----

constexpr const char* kFormats[3] = {"stl", "obj", "dae"};
const Eigen::Vector3d kScales[8] = {
    Eigen::Vector3d(1, 1, 1),
    Eigen::Vector3d(0.001, 0.001, 0.001),
    Eigen::Vector3d(1, 2, 3),
    Eigen::Vector3d(1e3, 1e3, 1e3),
    Eigen::Vector3d(1e-9, 1e-9, 1e-9),
    Eigen::Vector3d(1e9, 1, 1e-9),
    Eigen::Vector3d(1e-300, 1e-300, 1e-300),
    Eigen::Vector3d(1e300, 1e300, 1e300),
};

void CheckHull(const tvcbf::io::TriangleMesh& mesh, const tvcbf::HullPolytope& hp, int max_faces) {
  const tvcbf::Shape& s = hp.shape;
  CheckShape(s, "hull polytope");
  if (s.type() != tvcbf::ShapeType::kPolytope) Finding("HullPolytopeOf returned a non-polytope");
  if (!Finite(hp.p_MC)) Finding("hull polytope: p_MC not finite");
  if (!std::isfinite(hp.hausdorff) || hp.hausdorff < 0)
    Finding("hull polytope: Hausdorff distance " + std::to_string(hp.hausdorff));
  if (!hp.approximated && hp.hausdorff != 0) Finding("exact hull polytope with a Hausdorff distance");
  if (s.num_halfspaces() > max_faces) {
    Finding("hull polytope has " + std::to_string(s.num_halfspaces()) + " half-spaces, max_faces " +
            std::to_string(max_faces));
  }
  if (hp.approximated != (hp.hull_facets > max_faces))
    Finding("hull polytope: approximated flag does not match the facet count");
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  double size = 0;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    size = std::max(size, (v - hp.p_MC).norm());
  }
  const double tol = 1e-6 * size;
  for (size_t k = 0; k < mesh.vertices.size(); ++k) {
    const Eigen::Vector3d x = mesh.vertices[k] - hp.p_MC;
    for (int i = 0; i < s.num_halfspaces(); ++i) {
      const double excess = s.normals()[i].dot(x) - s.offsets()[i];
      if (excess > tol) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "mesh vertex %zu is outside half-space %d of the hull polytope by %.17g (size %.17g)", k, i,
                      excess, size);
        Finding(buf);
      }
    }
  }
  for (const auto& v : s.vertices()) {
    const Eigen::Vector3d x = v + hp.p_MC;
    if ((x - lo).minCoeff() < -tol || (hi - x).minCoeff() < -tol) {
      Finding("a hull polytope vertex lies outside the mesh's bounding box");
    }
  }
}

// An OBJ's `mtllib NAME` makes assimp 5.2.5 open NAME with its default file
// system, relative to the process' working directory (any file of the
// machine), and when that fails, its fallback "<model name>.mtl" is, for
// ReadFileFromMemory, the in-memory OBJ itself: the OBJ is parsed again as
// an MTL file, and a texture line before any newmtl writes through a null
// material (SIGSEGV; fuzz/README.md, finding 12). Such inputs are skipped:
// true if the bytes contain "mtllib" in any case.
bool ObjNamesMaterialLibrary(std::string_view bytes) {
  static constexpr std::string_view kKey = "mtllib";
  const auto it = std::search(bytes.begin(), bytes.end(), kKey.begin(), kKey.end(),
                              [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
  return it != bytes.end();
}

// assimp 5.2.5's COLLADA importer hangs, exhausts memory or crashes on small
// malformed inputs (fuzz/README.md, findings 8-10), so mesh-mode DAE inputs
// that may hit one of its known traps are skipped. DaeMayTrapAssimp is true
// when the raw bytes (comments included, so it errs on the side of skipping)
// may hold:
//   1. a <p> whose text up to "</p" has a character other than a digit, a
//      sign or whitespace (a '<', an entity or CDATA included): the index
//      loop of ColladaParser::ReadPrimitives, `while (*content)
//      { strtol10(content, &content); indices.push_back(..); }`, does not
//      advance over it and grows the vector until std::bad_alloc;
//   2. a count, offset, stride or set attribute whose value is not 1 to 3
//      decimal digits: they size reserve() calls (3 count (offset + 1)
//      indices) and bound loops;
//   3. a <float_array> without a count >= 1, or an <accessor> with
//      offset + count * stride above the smallest float_array count, or any
//      other *_array: ColladaParser::ExtractDataObjectFromChannel reads
//      &acc.mData->mValues[0] + offset + index * stride without checking the
//      array's size (a null dereference for an empty array, a heap over-read
//      beyond it);
//   4. <instance_node> (node instancing, recursive in ColladaLoader).
int AttributeValue(std::string_view tag, std::string_view name, int absent);

bool DaeMayTrapAssimp(std::string_view b) {
  const auto name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '.' || c == '-';
  };
  // The start tags "<NAME ...>" of an element name.
  const auto start_tags = [&](std::string_view name, auto&& visit) {
    const std::string open = "<" + std::string(name);
    for (size_t at = b.find(open); at != std::string_view::npos; at = b.find(open, at + 1)) {
      if (at + open.size() < b.size() && name_char(b[at + open.size()])) continue;  // a longer name
      const size_t gt = b.find('>', at);
      if (gt == std::string_view::npos) return false;  // unterminated: reject
      if (!visit(b.substr(at, gt + 1 - at), gt)) return false;
    }
    return true;
  };
  // 1.
  const bool p_ok = start_tags("p", [&](std::string_view tag, size_t gt) {
    if (tag.size() >= 2 && tag[tag.size() - 2] == '/') return true;  // <p/>: no content
    const size_t end = b.find("</p", gt);
    if (end == std::string_view::npos) return false;
    for (size_t i = gt + 1; i < end; ++i) {
      const char c = b[i];
      if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == ' ' || c == '\t' || c == '\r' ||
            c == '\n')) {
        return false;
      }
    }
    return true;
  });
  if (!p_ok) return true;
  // 2.
  for (const std::string_view attr : {"count", "offset", "stride", "set"}) {
    for (size_t at = b.find(attr); at != std::string_view::npos; at = b.find(attr, at + 1)) {
      size_t i = at + attr.size();
      while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
      if (i >= b.size() || b[i] != '=') continue;  // not an attribute
      ++i;
      while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
      if (i >= b.size() || (b[i] != '"' && b[i] != '\'')) return true;
      const size_t close = b.find(b[i], i + 1);
      if (close == std::string_view::npos) return true;
      const std::string_view value = b.substr(i + 1, close - i - 1);
      if (value.empty() || value.size() > 3) return true;
      for (char c : value) {
        if (!std::isdigit(static_cast<unsigned char>(c))) return true;
      }
    }
  }
  // 3. (every count / offset / stride is now 1 to 3 digits where present)
  for (size_t at = b.find("_array"); at != std::string_view::npos; at = b.find("_array", at + 1)) {
    if (at < 5 || b.substr(at - 5, 5) != "float") return true;
  }
  int smallest = 1000;
  const bool arrays_ok = start_tags("float_array", [&](std::string_view tag, size_t) {
    smallest = std::min(smallest, AttributeValue(tag, "count", 0));
    return smallest >= 1;
  });
  if (!arrays_ok) return true;
  const bool accessors_ok = start_tags("accessor", [&](std::string_view tag, size_t) {
    return AttributeValue(tag, "offset", 0) + AttributeValue(tag, "count", 0) * AttributeValue(tag, "stride", 1) <=
           smallest;
  });
  if (!accessors_ok) return true;
  // 4.
  return b.find("instance_node") != std::string_view::npos;
}

// The value of attribute `name` in a start tag whose numeric attributes are
// 1 to 3 digits (DaeMayTrapAssimp, 2.), `absent` if it has none; 1000 (too
// large) if the tag is not that simple.
int AttributeValue(std::string_view tag, std::string_view name, int absent) {
  for (size_t at = tag.find(name); at != std::string_view::npos; at = tag.find(name, at + 1)) {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(tag[at - 1]))) continue;  // inside another name
    size_t i = at + name.size();
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (i >= tag.size() || tag[i] != '=') continue;
    ++i;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i]))) ++i;
    if (i >= tag.size() || (tag[i] != '"' && tag[i] != '\'')) return 1000;
    int v = 0;
    for (++i; i < tag.size() && std::isdigit(static_cast<unsigned char>(tag[i])); ++i) v = 10 * v + (tag[i] - '0');
    return v;
  }
  return absent;
}

// Returns -1 for a skipped input.
int MeshMode(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  const char* format = kFormats[data[1] % 3];
  const int max_faces = tvcbf::kMinHullMaxFaces + data[2] % (tvcbf::kMaxHalfspaces - tvcbf::kMinHullMaxFaces + 1);
  const Eigen::Vector3d& scale = kScales[data[3] % 8];
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 4, size - 4);
  if (format == std::string_view("obj") && ObjNamesMaterialLibrary(bytes)) {
    if (Print()) std::fprintf(stderr, "mesh mode: skipped (an OBJ with mtllib)\n");
    return -1;
  }
  if (format == std::string_view("dae") && DaeMayTrapAssimp(bytes)) {
    if (Print())
      std::fprintf(stderr, "mesh mode: skipped (COLLADA that may make assimp 5.2.5 loop, exhaust memory or crash)\n");
    return -1;
  }
  if (Print()) {
    std::fprintf(stderr, "mesh mode: format %s, max_faces %d, scale %g %g %g, %zu bytes\n", format, max_faces,
                 scale.x(), scale.y(), scale.z(), bytes.size());
  }
  tvcbf::io::TriangleMesh mesh;
  try {
    mesh = tvcbf::io::ParseMeshBytes(bytes, format, "fuzz.mesh", scale);
  } catch (const std::invalid_argument& e) {
    if (Print()) std::fprintf(stderr, "  ParseMeshBytes: %s\n", e.what());
    return 0;
  }
  const int n = static_cast<int>(mesh.vertices.size());
  for (const auto& v : mesh.vertices) {
    if (!Finite(v)) Finding("ParseMeshBytes returned a non-finite vertex");
  }
  if (mesh.triangles.empty()) Finding("ParseMeshBytes returned no triangles");
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= n) Finding("ParseMeshBytes returned a triangle index out of range");
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) Finding("ParseMeshBytes returned a degenerate triangle");
  }
  if (!tvcbf::io::ClosedMeshProblem(mesh).empty()) Finding("ParseMeshBytes returned a mesh that is not closed");
  if (Print()) std::fprintf(stderr, "  mesh: %d vertices, %zu triangles\n", n, mesh.triangles.size());
  tvcbf::HullPolytope hp;
  try {
    hp = tvcbf::HullPolytopeOf(mesh.vertices, max_faces, "mesh vertices");
  } catch (const std::invalid_argument& e) {
    if (Print()) std::fprintf(stderr, "  HullPolytopeOf: %s\n", e.what());
    return 0;
  }
  if (Print()) {
    std::fprintf(stderr, "  hull: %d facets, polytope %d half-spaces, approximated %d, hausdorff %g\n", hp.hull_facets,
                 hp.shape.num_halfspaces(), hp.approximated ? 1 : 0, hp.hausdorff);
  }
  CheckHull(mesh, hp, max_faces);
  return 0;
}

// ---- URDF mode ----

// Returns -1 for a skipped input (libFuzzer: do not add it to the corpus).
int UrdfMode(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> fields;
  // Text, base and tip end at a NUL; the options are the rest (NUL bytes included).
  for (size_t start = 0;;) {
    const size_t nul = fields.size() == 3 ? std::string::npos : input.find('\0', start);
    fields.push_back(input.substr(start, nul == std::string::npos ? std::string::npos : nul - start));
    if (nul == std::string::npos) break;
    start = nul + 1;
  }
  tvcbf::io::UrdfRobotOptions options;
  options.package_dirs = {MeshDir().string()};
  options.use_ros_package_path = false;
  if (fields.size() > 1) options.base_link = fields[1];
  if (fields.size() > 2) options.tip_link = fields[2];
  if (fields.size() > 3 && !fields[3].empty()) {
    const auto o = reinterpret_cast<const unsigned char*>(fields[3].data());
    options.hull_max_faces = tvcbf::kMinHullMaxFaces + o[0] % (tvcbf::kMaxHalfspaces - tvcbf::kMinHullMaxFaces + 1);
    if (fields[3].size() > 1) options.fuse_capsules = (o[1] & 1) == 0;
  }
  const std::string& xml = fields[0];
  if (!FilesInsideMeshDir(xml, options)) {
    if (Print()) std::fprintf(stderr, "urdf mode: skipped (a filename resolves outside %s)\n", MeshDir().c_str());
    return -1;
  }
  if (Print()) {
    std::fprintf(
        stderr,
        "urdf mode: %zu bytes of text, base_link \"%s\", tip_link \"%s\", hull_max_faces %d, fuse_capsules %d\n",
        xml.size(), options.base_link.c_str(), options.tip_link.c_str(), options.hull_max_faces,
        options.fuse_capsules ? 1 : 0);
  }
  tvcbf::io::UrdfRobot robot;
  try {
    robot = tvcbf::io::ParseUrdfRobot(xml, options, "fuzz.urdf", MeshDir().string());
  } catch (const std::invalid_argument& e) {
    if (Print()) std::fprintf(stderr, "  ParseUrdfRobot: %s\n", e.what());
    return 0;
  }
  const tvcbf::RobotModel& m = robot.model;
  if (Print()) std::fprintf(stderr, "  robot: %d frames, %d primitives\n", m.chain.num_frames(), m.num_primitives());
  if (m.shapes.size() != m.attachments.size() || m.shapes.size() != robot.sources.size()) {
    Finding("ParseUrdfRobot: shapes, attachments and sources are not parallel");
  }
  for (size_t i = 0; i < m.shapes.size(); ++i) {
    const std::string what = "URDF primitive " + std::to_string(i) + " (" + m.attachments[i].name + ")";
    CheckShape(m.shapes[i], what);
    const tvcbf::PrimitiveAttachment& a = m.attachments[i];
    if (a.frame < 0 || a.frame >= m.chain.num_frames()) Finding(what + ": frame out of range");
    const Eigen::Matrix3d& R = a.X_LP.rotation();
    if (!Finite(a.X_LP.translation()) || !R.allFinite() ||
        (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9) {
      Finding(what + ": attachment pose not finite or not a rotation");
    }
    const tvcbf::io::CollisionSource& src = robot.sources[i];
    if (!std::isfinite(src.hausdorff) || src.hausdorff < 0) Finding(what + ": Hausdorff distance not finite or < 0");
    if (src.element == "mesh") {
      std::error_code ec;
      if (!Inside(fs::weakly_canonical(src.file, ec), MeshDir()))
        Finding(what + ": mesh file outside the mesh directory: " + src.file);
      if (src.mesh_vertices < 4 || src.hull_facets < 4) Finding(what + ": mesh with < 4 vertices or hull facets");
    }
  }
  return 0;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  MeshDir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    if ((data[0] == 'M' ? MeshMode(data, size) : UrdfMode(data, size)) < 0) return -1;
  } catch (const std::invalid_argument&) {
    // Input errors that escaped a mode's own handler (e.g. the path check's).
  } catch (const std::exception& e) {
    Finding("unexpected exception", &e);
  } catch (...) {
    Finding("unexpected non-std exception");
  }
  return 0;
}
