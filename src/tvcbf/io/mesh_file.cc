#include "tvcbf/io/mesh_file.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <tinyxml2.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "tvcbf/common/format.h"

namespace tvcbf::io {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& what) { throw MeshError(source + ": " + what); }

bool ContainsNoCase(std::string_view text, std::string_view key) {
  return std::search(text.begin(), text.end(), key.begin(), key.end(), [](char a, char b) {
           return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
         }) != text.end();
}

// OBJ material libraries are irrelevant to collision geometry, and assimp
// 5.2.5 opens `mtllib NAME` relative to the working directory (any file),
// then parses the OBJ itself as the library, which can crash it
// (fuzz/README.md): the lines are dropped before parsing.
std::string WithoutMaterialLibraries(std::string_view bytes) {
  std::string out;
  out.reserve(bytes.size());
  size_t start = 0;
  while (start < bytes.size()) {
    size_t end = bytes.find('\n', start);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(start, end - start);
    size_t i = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const bool mtllib = line.size() - i >= 6 && ContainsNoCase(line.substr(i, 6), "mtllib");
    if (!mtllib) out.append(line.data(), line.size());
    if (end < bytes.size()) out.push_back('\n');
    start = end + 1;
  }
  return out;
}

// A non-negative decimal integer of at most 9 digits, or -1.
long long SmallCount(const char* text) {
  if (text == nullptr || *text == '\0') return -1;
  long long v = 0;
  int digits = 0;
  for (const char* c = text; *c != '\0'; ++c) {
    if (!std::isdigit(static_cast<unsigned char>(*c)) || ++digits > 9) return -1;
    v = 10 * v + (*c - '0');
  }
  return v;
}

// Whitespace-separated tokens of an element's text; each must pass `ok`.
long long CountTokens(const tinyxml2::XMLElement* e, bool (*ok)(const std::string&), std::string* bad) {
  const char* text = e->GetText();
  if (text == nullptr) return 0;
  std::istringstream in(text);
  std::string tok;
  long long n = 0;
  while (in >> tok) {
    if (!ok(tok)) {
      *bad = tok;
      return -1;
    }
    ++n;
  }
  return n;
}

bool IsInteger(const std::string& t) {
  size_t i = (t[0] == '+' || t[0] == '-') ? 1 : 0;
  if (i == t.size() || t.size() - i > 10) return false;
  for (; i < t.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
  }
  return true;
}

bool IsNumber(const std::string& t) {
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return end != t.c_str() && *end == '\0';
}

// assimp 5.2.5's Collada reader trusts counts and index lists: it loops on
// a non-numeric <p>, reads past (or through a null) float array whose count
// or accessor does not fit, and reserves memory by unchecked counts
// (fuzz/README.md). A Collada document is checked structurally first:
// every count / offset / stride / set attribute a small non-negative
// integer, every <float_array> with a count equal to its number of numbers,
// every accessor within its array, index lists (<p>, <vcount>, <v>, <h>) of
// integers, primitive counts within their index lists, and no node
// instancing. A failure names the element.
void CheckCollada(std::string_view bytes, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(bytes.data(), bytes.size()) != tinyxml2::XML_SUCCESS) {
    Fail(source, std::string("is not a valid Collada document (XML: ") + (doc.ErrorName() ? doc.ErrorName() : "?") + ")");
  }
  std::map<std::string, long long> array_count;
  std::vector<const tinyxml2::XMLElement*> stack = {doc.RootElement()}, accessors, primitives;
  if (doc.RootElement() == nullptr) Fail(source, "is not a valid Collada document (no root element)");
  while (!stack.empty()) {
    const tinyxml2::XMLElement* e = stack.back();
    stack.pop_back();
    const std::string name = e->Name();
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
      const std::string an = a->Name();
      if ((an == "count" || an == "offset" || an == "stride" || an == "set") && SmallCount(a->Value()) < 0) {
        Fail(source, "Collada <" + name + "> " + an + " must be a non-negative integer below 1e9, got \"" + a->Value() + "\"");
      }
    }
    std::string bad;
    if (name == "instance_node") Fail(source, "Collada <instance_node> (node instancing) is not supported");
    if (name.size() > 6 && name.compare(name.size() - 6, 6, "_array") == 0) {
      if (name != "float_array") Fail(source, "Collada <" + name + "> is not supported (only <float_array>)");
      const long long count = SmallCount(e->Attribute("count"));
      const long long n = CountTokens(e, IsNumber, &bad);
      if (n < 0) Fail(source, "Collada <float_array> holds a non-number \"" + bad + "\"");
      if (count < 1 || count != n) {
        Fail(source, "Collada <float_array> count must be >= 1 and equal its " + std::to_string(n) + " numbers, got " +
                         (e->Attribute("count") ? std::string("\"") + e->Attribute("count") + "\"" : std::string("none")));
      }
      if (const char* id = e->Attribute("id")) array_count[id] = count;
    } else if (name == "p" || name == "vcount" || name == "v" || name == "h") {
      if (CountTokens(e, IsInteger, &bad) < 0) Fail(source, "Collada <" + name + "> holds a non-integer \"" + bad + "\"");
    } else if (name == "accessor") {
      accessors.push_back(e);
    } else if (name == "triangles" || name == "polylist" || name == "polygons" || name == "lines" || name == "linestrips" ||
               name == "trifans" || name == "tristrips") {
      primitives.push_back(e);
    }
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) stack.push_back(c);
  }
  for (const tinyxml2::XMLElement* a : accessors) {
    const char* src = a->Attribute("source");
    const auto it = src != nullptr && src[0] == '#' ? array_count.find(src + 1) : array_count.end();
    if (it == array_count.end()) Fail(source, "Collada <accessor> source must name a <float_array> of the document");
    const long long count = SmallCount(a->Attribute("count")), offset = a->Attribute("offset") ? SmallCount(a->Attribute("offset")) : 0;
    const long long stride = a->Attribute("stride") ? SmallCount(a->Attribute("stride")) : 1;
    if (count < 0 || offset + count * std::max(stride, 1LL) > it->second) {
      Fail(source, "Collada <accessor> of \"" + std::string(src) + "\" reaches beyond its " + std::to_string(it->second) + " values");
    }
  }
  for (const tinyxml2::XMLElement* prim : primitives) {
    long long indices = 0;
    std::string bad;
    for (const tinyxml2::XMLElement* p = prim->FirstChildElement("p"); p != nullptr; p = p->NextSiblingElement("p")) {
      indices += CountTokens(p, IsInteger, &bad);
    }
    const long long count = prim->Attribute("count") ? SmallCount(prim->Attribute("count")) : 0;
    if (count > indices) {
      Fail(source, "Collada <" + std::string(prim->Name()) + "> count " + std::to_string(count) + " exceeds its " +
                       std::to_string(indices) + " indices");
    }
  }
}

}  // namespace

TriangleMesh ParseMeshBytes(std::string_view bytes, std::string_view format_hint, const std::string& source,
                            const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || !(scale.minCoeff() > 0)) {
    Fail(source, "scale must be finite and > 0 per axis, got " + FormatVector(scale));
  }
  if (bytes.empty()) Fail(source, "the mesh file is empty");
  // Guards against assimp 5.2.5's known failures on malformed files (see
  // WithoutMaterialLibraries, CheckCollada); the format is assimp's choice
  // (by the hint, then by the content), so both apply whatever the hint.
  const bool binary_stl = format_hint == "stl" && !(bytes.size() >= 5 && bytes.substr(0, 5) == "solid");
  const std::string cleaned = binary_stl ? std::string(bytes) : WithoutMaterialLibraries(bytes);
  const size_t first = bytes.find_first_not_of(" \t\r\n\xef\xbb\xbf");
  const bool xml = first != std::string_view::npos && bytes[first] == '<';
  if (format_hint == "dae" || (xml && ContainsNoCase(bytes.substr(0, std::min<size_t>(bytes.size(), 1 << 16)), "collada"))) {
    CheckCollada(cleaned, source);
  }
  bytes = cleaned;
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
