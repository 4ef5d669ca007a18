#pragma once
// Scenario files (YAML, schema in docs/scenarios.md) -> sim::Scenario.
//
// The YAML document is converted to a JSON tree, command-line overrides
// (`--set path=value`) are applied to that tree, and the tree is parsed
// strictly: unknown keys, wrong types and out-of-range values are errors
// whose message names the file, the field (as a dotted path, e.g.
// `obstacles.0.motion.velocity`) and the value.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tvcbf/io/errors.h"
#include "tvcbf/io/yaml.h"
#include "tvcbf/sim/scenario.h"

namespace tvcbf::io {


/// Applies `path=value` (value in YAML syntax: 2, -6.5, [-6, 0, 0], tvcbf,
/// {type: sphere, radius: 1}). Path segments are object keys or array
/// indices; missing object keys are created (so a section left to its
/// defaults can be set; unknown fields are then rejected by ParseScenario)
/// and the last segment may be the next array index (append). Throws
/// ScenarioError naming the override.
void ApplyOverride(nlohmann::json& doc, const std::string& assignment);

/// Parses a scenario tree (throws JsonInputError naming the field); the
/// defaults of what it leaves out are filled (sim::CompleteDefaults). An arm's
/// robot file (`robot.model`) is resolved relative to base_dir.
sim::Scenario ParseScenario(const nlohmann::json& doc, const std::string& base_dir = "");

/// File + overrides -> validated scenario. Throws ScenarioError whose message
/// starts with the file name.
sim::Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides,
                           nlohmann::json* resolved = nullptr);

}  // namespace tvcbf::io
