#pragma once
// `tvcbf run FILE --out DIR [--seed N] [--set path=value ...]`: runs one
// scenario and writes DIR/log.csv, DIR/summary.json, DIR/geometry.json and
// DIR/scenario.yaml (the scenario as run, overrides applied; `tvcbf run
// DIR/scenario.yaml` repeats the run). Formats:
// docs/scenarios.md ("Outputs").

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tvcbf/command.h"
#include "tvcbf/sim/run.h"

namespace tvcbf::tool {

struct RunOptions {
  std::string file;
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  bool quiet = false;
};

Command AddRunCommand(CLI::App& app);

/// Runs the command; returns the exit code (kExitUsage for a bad scenario).
int RunRunCommand(const RunOptions& options);

}  // namespace tvcbf::tool
