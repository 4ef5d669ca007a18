#include "tvcbf/run_command.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string_view>

#include <CLI/CLI.hpp>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/io/run_output.h"
#include "tvcbf/view_command.h"

namespace tvcbf::tool {

using namespace tvcbf::io;  // the tool reads and writes through the io module
namespace {

using nlohmann::ordered_json;

}  // namespace

int RunRunCommand(const RunOptions& o) {
  sim::Scenario scenario;
  nlohmann::json resolved;
  try {
    std::vector<std::string> overrides = o.overrides;
    if (o.seed) overrides.push_back("seed=" + std::to_string(*o.seed));
    scenario = io::LoadScenario(o.file, overrides, &resolved);
  } catch (const io::ScenarioError& e) {
    std::cerr << "tvcbf run: " << e.what() << "\n";
    return kExitUsage;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec || !fs::is_directory(o.out_dir)) {
    std::cerr << "tvcbf run: --out " << o.out_dir << ": cannot create the directory" << (ec ? ": " + ec.message() : "")
              << "\n";
    return kExitUsage;
  }
  sim::RunResult result;
  try {
    result = sim::RunScenario(scenario);
  } catch (const std::invalid_argument& e) {
    std::cerr << "tvcbf run: " << o.file << ": " << e.what() << "\n";
    return kExitUsage;
  }
  const fs::path dir(o.out_dir);
  try {
    io::WriteRunOutputs(dir, scenario, result, resolved);
  } catch (const std::exception& e) {
    std::cerr << "tvcbf run: " << e.what() << "\n";
    return kExitFailure;
  }
  if (!o.quiet) {
    const sim::RunSummary& s = result.summary;
    const auto relaxed = s.status_counts.find("relaxed");
    const int num_relaxed = relaxed == s.status_counts.end() ? 0 : relaxed->second;
    const bool escape = scenario.controller.type == sim::ControllerType::kTvcbf &&
                        scenario.controller.escape.mode != EscapeMode::kNone;
    const std::string escaped = escape ? ", escaped " + std::to_string(s.escaped_ticks) : "";
    std::printf("%s (%s, seed %llu): %s, min distance %.3f m, min h_true %.3f, goal %s, max |dy| %.3f m, "
                "relaxed %d of %d ticks (max slack %.3g%s), step %.1f us median\n",
                s.scenario.c_str(), s.controller.c_str(), static_cast<unsigned long long>(s.seed),
                s.collided ? "COLLIDED" : "safe", s.min_distance, s.min_h_true, s.goal_reached ? "reached" : "not reached",
                s.max_abs_y, num_relaxed, s.ticks, s.max_slack, escaped.c_str(), s.step_time_us.median);
  }
  return kExitOk;
}

Command AddRunCommand(CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  auto* sub = app.add_subcommand("run", "Run a scenario file; write log.csv, summary.json, geometry.json to --out");
  sub->add_option("file", opts->file, "Scenario file (YAML, docs/scenarios.md)")->required();
  sub->add_option("--out", opts->out_dir, "Output directory (created if missing)")->required();
  auto seed = std::make_shared<std::string>();
  CLI::Option* seed_opt =
      sub->add_option("--seed", *seed, "Seed, an integer in [0, 2^64 - 1] (overrides the file's seed)")->type_name("N");
  sub->add_option("--set", opts->overrides, "Override a field: path=value (YAML value), e.g. controller.k=2")
      ->allow_extra_args(false);
  sub->add_flag("--quiet", opts->quiet, "Do not print the one-line summary");
  auto viewer = std::make_shared<bool>(false);
  sub->add_flag("--viewer", *viewer, "Also write DIR/replay.html, the 3D replay page (as `tvcbf view DIR`)");
  return Command{sub, [opts, seed, seed_opt, viewer] {
                   if (seed_opt->count() > 0) {
                     const auto s = ParseUnsigned(*seed);
                     if (!s) {
                       std::cerr << "tvcbf run: --seed must be an integer in [0, 2^64 - 1], got " << *seed
                                 << "\nRun 'tvcbf run --help' for more information.\n";
                       return kExitUsage;
                     }
                     opts->seed = *s;
                   }
                   const int rc = RunRunCommand(*opts);
                   if (rc != kExitOk || !*viewer) return rc;
                   try {  // after the run's outputs are written: the page is made from them
                     WriteReplayPage(opts->out_dir);
                   } catch (const std::exception& e) {
                     std::cerr << "tvcbf run: --viewer: " << e.what() << "\n";
                     return kExitFailure;
                   }
                   return rc;
                 }};
}

}  // namespace tvcbf::tool
