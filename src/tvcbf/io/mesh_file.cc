#include "tvcbf/io/mesh_file.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "tvcbf/common/format.h"

namespace tvcbf::io {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& what) { throw MeshError(source + ": " + what); }

}  // namespace

TriangleMesh ParseMeshBytes(std::string_view bytes, std::string_view format_hint, const std::string& source,
                            const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || !(scale.minCoeff() > 0)) {
    Fail(source, "scale must be finite and > 0 per axis, got " + FormatVector(scale));
  }
  if (bytes.empty()) Fail(source, "the mesh file is empty");
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Points and lines are not surfaces: drop them.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const std::string hint(format_hint);
  const aiScene* scene = importer.ReadFileFromMemory(
      bytes.data(), bytes.size(), aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_SortByPType,
      hint.c_str());
  if (scene == nullptr) {
    const std::string why = importer.GetErrorString();
    Fail(source, "cannot be read as a mesh (assimp: " + (why.empty() ? std::string("unknown error") : why) + ")");
  }
  TriangleMesh mesh;
  std::map<std::array<double, 3>, int> index;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    std::vector<int> id(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      const Eigen::Vector3d x = Eigen::Vector3d(p.x, p.y, p.z).cwiseProduct(scale);
      if (!x.allFinite()) {
        Fail(source, "vertex " + std::to_string(v) + " of mesh " + std::to_string(m) + " is not finite: " + FormatVector(x));
      }
      const auto [it, inserted] = index.emplace(std::array<double, 3>{x.x(), x.y(), x.z()}, static_cast<int>(mesh.vertices.size()));
      if (inserted) mesh.vertices.push_back(x);
      id[v] = it->second;
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      const std::array<int, 3> t = {id[face.mIndices[0]], id[face.mIndices[1]], id[face.mIndices[2]]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // degenerate after welding
      mesh.triangles.push_back(t);
    }
  }
  if (mesh.triangles.empty()) Fail(source, "has no triangles");
  if (const std::string problem = ClosedMeshProblem(mesh); !problem.empty()) {
    Fail(source, "is not a closed mesh: " + problem);
  }
  return mesh;
}

TriangleMesh LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) Fail(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) Fail(path, "is a directory, not a mesh file");
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) Fail(path, "cannot read the file");
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ParseMeshBytes(ss.str(), ext, path, scale);
}

std::string ClosedMeshProblem(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  int bad = 0;
  std::string first;
  for (const auto& [edge, n] : uses) {
    if (n == 2) continue;
    if (bad++ == 0) {
      first = "the edge " + FormatVector(mesh.vertices[edge.first]) + " - " + FormatVector(mesh.vertices[edge.second]) +
              " belongs to " + std::to_string(n) + " triangle" + (n == 1 ? "" : "s") + " (a closed surface has 2)";
    }
  }
  if (bad == 0) return {};
  return first + (bad > 1 ? "; " + std::to_string(bad) + " such edges" : "");
}

std::string ToBinaryStl(const TriangleMesh& mesh) {
  std::string out(80, '\0');
  const std::string header = "tvcbf binary STL";
  out.replace(0, header.size(), header);
  auto put_u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  auto put_f32 = [&](double v) {
    const float f = static_cast<float>(v);
    out.append(reinterpret_cast<const char*>(&f), 4);
  };
  put_u32(static_cast<uint32_t>(mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (const Eigen::Vector3d* v : {&n, &a, &b, &c}) {
      put_f32(v->x());
      put_f32(v->y());
      put_f32(v->z());
    }
    out.append(2, '\0');
  }
  return out;
}

}  // namespace tvcbf::io
