#pragma once
// A run's output files (formats: docs/scenarios.md, "Outputs"):
//   log.csv        one row per control tick (RunLog), %.9g, "nan" for NaN;
//   summary.json   the RunSummary (non-finite numbers as null);
//   geometry.json  the primitives (outlines for the planar plots, parameters
//                  and support points for the 3D replay), pair and h names;
//   scenario.yaml  the scenario tree as run (overrides applied).

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tvcbf/sim/run.h"
#include "tvcbf/sim/scenario.h"

namespace tvcbf::io {

/// summary.json of a run.
nlohmann::ordered_json SummaryToJson(const sim::RunSummary& summary, const std::string& description);
/// geometry.json: the primitives' outlines and parameters for plotting.
nlohmann::ordered_json GeometryToJson(const sim::Scenario& scenario, const sim::RunLog& log);
/// Writes log.csv (throws std::runtime_error "cannot write FILE").
void WriteLogCsv(const sim::RunLog& log, const std::string& file);
/// Writes j.dump(2) and a newline (throws std::runtime_error "cannot write FILE").
void WriteJson(const nlohmann::ordered_json& j, const std::filesystem::path& file);
/// Writes log.csv, summary.json, geometry.json and scenario.yaml (the tree
/// `resolved`) into the existing directory `dir`.
void WriteRunOutputs(const std::filesystem::path& dir, const sim::Scenario& scenario, const sim::RunResult& result,
                     const nlohmann::json& resolved);

}  // namespace tvcbf::io
