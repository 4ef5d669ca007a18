#include "tvcbf/io/yaml.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

namespace tvcbf::io {
namespace {

using nlohmann::json;

// ------------------------------------------------------------------ YAML -> JSON

// Parses without building anything (to count a text's documents).
class NoEvents final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

json ScalarToJson(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return s;  // quoted: a string
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf") return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") return -std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  // Integers first (seeds need all 64 bits), then floating point.
  {
    std::istringstream is(s);
    long long v = 0;
    if ((is >> v) && is.eof()) return v;
  }
  {
    std::istringstream is(s);
    unsigned long long v = 0;
    if (s[0] != '-' && (is >> v) && is.eof()) return v;
  }
  {
    std::istringstream is(s);
    double v = 0;
    if ((is >> v) && is.eof()) return v;
  }
  return s;
}

// YAML aliases can make a few hundred bytes expand to 10^8 nodes (an
// "alias bomb"); a scenario has a few hundred, so the conversion stops at
// this many nodes, or at this many bytes of scalar text (a long scalar
// aliased many times).
constexpr long kMaxYamlNodes = 1000000;
constexpr long kMaxYamlBytes = 64L << 20;

struct YamlBudget {
  long nodes = kMaxYamlNodes, bytes = kMaxYamlBytes;
};

json ToJson(const YAML::Node& n, int depth, YamlBudget* budget) {
  if (depth > 64) throw ScenarioError("nesting deeper than 64 levels");
  if (--budget->nodes < 0) {
    throw ScenarioError("expands to more than " + std::to_string(kMaxYamlNodes) + " nodes (YAML aliases?)");
  }
  if (n.IsScalar() && (budget->bytes -= static_cast<long>(n.Scalar().size())) < 0) {
    throw ScenarioError("expands to more than " + std::to_string(kMaxYamlBytes) + " bytes of text (YAML aliases?)");
  }
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Scalar: return ScalarToJson(n);
    case YAML::NodeType::Sequence: {
      json a = json::array();
      for (const auto& e : n) a.push_back(ToJson(e, depth + 1, budget));
      return a;
    }
    case YAML::NodeType::Map: {
      json o = json::object();
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) throw ScenarioError("a mapping key is not a scalar (line " + std::to_string(kv.first.Mark().line + 1) + ")");
        const std::string key = kv.first.Scalar();
        if (o.contains(key)) {
          throw ScenarioError("duplicate key \"" + key + "\" (line " + std::to_string(kv.first.Mark().line + 1) + ")");
        }
        o[key] = ToJson(kv.second, depth + 1, budget);
      }
      return o;
    }
  }
  return nullptr;
}

void EmitYaml(YAML::Emitter& e, const nlohmann::json& j) {
  if (j.is_object()) {
    e << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      e << YAML::Key << it.key() << YAML::Value;
      EmitYaml(e, it.value());
    }
    e << YAML::EndMap;
  } else if (j.is_array()) {
    bool flat = true;
    for (const auto& x : j) flat = flat && !x.is_structured();
    e << (flat ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& x : j) EmitYaml(e, x);
    e << YAML::EndSeq;
  } else if (j.is_string()) {
    e << YAML::DoubleQuoted << j.get<std::string>();
  } else if (j.is_boolean()) {
    e << (j.get<bool>() ? "true" : "false");
  } else if (j.is_number_unsigned()) {
    e << j.get<std::uint64_t>();
  } else if (j.is_number_integer()) {
    e << j.get<std::int64_t>();
  } else if (j.is_number()) {
    const double v = j.get<double>();
    if (std::isnan(v)) {
      e << ".nan";
    } else if (std::isinf(v)) {
      e << (v > 0 ? ".inf" : "-.inf");
    } else {
      e << v;
    }
  } else {
    e << YAML::Null;
  }
}

}  // namespace

json ParseYamlText(const std::string& text, const std::string& what) {
  YAML::Node root;
  try {
    // Load alone would silently use the first of several documents ("---"
    // separators), so the documents are counted first, stopping at two:
    // yaml-cpp 0.7's LoadAll never returns on some inputs (a lone ",",
    // yaml-cpp issue 1040), it keeps producing empty documents.
    std::istringstream in(text);
    YAML::Parser parser(in);
    NoEvents none;
    int documents = 0;
    while (documents < 2 && parser.HandleNextDocument(none)) ++documents;
    if (documents > 1) {
      // Without a document marker a second document is yaml-cpp failing to
      // make progress on malformed text (e.g. a lone ","), not a second document.
      if (text.find("---") == std::string::npos && text.find("...") == std::string::npos) {
        throw ScenarioError(what + ": YAML syntax error: not a valid YAML document");
      }
      throw ScenarioError(what + ": must hold one YAML document, got more than one");
    }
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(what + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  try {
    YamlBudget budget;
    return ToJson(root, 0, &budget);
  } catch (const ScenarioError& e) {
    throw ScenarioError(what + ": " + e.what());
  }
}

json LoadYamlFile(const std::string& file) {
  // A directory opens as a stream but reads as empty (it would be reported
  // as an empty document).
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw ScenarioError(file + ": cannot read the file: it is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(file + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ScenarioError(file + ": cannot read the file");
  return ParseYamlText(ss.str(), file);
}

std::string ToYaml(const nlohmann::json& doc) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  EmitYaml(e, doc);
  return e.c_str();
}

}  // namespace tvcbf::io
