#pragma once
// YAML <-> the JSON tree every io parser reads. Scenario and robot files are
// YAML; they are converted to a JSON tree (nlohmann::json) first, so one set
// of strict field readers (shape_json.h) serves YAML and JSON input alike.

#include <string>

#include <nlohmann/json.hpp>

#include "tvcbf/io/errors.h"

namespace tvcbf::io {

/// Reads a YAML file into a JSON tree. Numbers, booleans and null are typed
/// (a quoted scalar stays a string); .inf / -.inf are numbers. The file must
/// hold one YAML document; aliases may expand to at most 10^6 nodes and
/// 64 MiB of text. Throws ScenarioError whose message starts with the file.
nlohmann::json LoadYamlFile(const std::string& file);
/// The same for YAML text (`what` names it in messages).
nlohmann::json ParseYamlText(const std::string& text, const std::string& what);

/// A JSON tree as YAML that LoadYamlFile reads back to the same tree:
/// strings double-quoted (so "2" stays a string), +-inf as .inf / -.inf,
/// numbers with 17 significant digits.
std::string ToYaml(const nlohmann::json& doc);

}  // namespace tvcbf::io
