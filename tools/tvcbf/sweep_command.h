#pragma once
// `tvcbf sweep FILE --grid PATH=V1,V2,... [--grid ...] --seeds N --out DIR
//  [--first-seed S] [--threads T] [--shard i/n | --shard slurm]
//  [--set PATH=VALUE ...] [--resume] [--quiet]`: the product of the grids x
// the seeds S .. S+N-1, each run exactly what
// `tvcbf run FILE --seed s --set PATH=V ...` gives (the --set overrides
// first, then the grid point's), on T threads. Writes
//   DIR/runs.jsonl  one line per run as runs finish: {"point": p, "grid":
//                   {PATH: VALUE, ...}, then the run's summary.json fields},
//                   or {"point", "grid", "seed", "error"} for a run that
//                   failed; rewritten in (point, seed) order at the end;
//   DIR/sweep.json  the sweep's definition (file, file_fnv1a, set, grid, seeds, shard)
//                   and its counts (no timings: merged = unsharded, byte for byte);
//   DIR/sweep.csv   one row per grid point: runs, failed runs, collision and
//                   unsafe rates with Wilson 95 % intervals, quantiles of
//                   min_distance, min_h_true, the step time, time to goal and
//                   max_abs_y.
// Job j = point * N + seed index (points in row-major order, the last grid
// fastest); `--shard i/n` runs the jobs with j % n == i; `--shard slurm`
// takes i, n from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT (i counted
// from SLURM_ARRAY_TASK_MIN, default 0). `--resume` keeps the runs already
// in DIR/runs.jsonl of the same sweep and runs only the others (failed runs
// are run again). One sweep = the same scenario file content (FNV-1a hash in
// sweep.json; the path may differ), --set, --grid and seeds.
//
// `tvcbf sweep merge DIR... --out DIR` joins the shards of one sweep (they
// must be one sweep, and together hold every run
// exactly once); the merged directory equals the unsharded sweep's byte for
// byte. Formats: docs/cluster.md.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tvcbf/batch_command.h"
#include "tvcbf/command.h"
#include "tvcbf/sim/run.h"

namespace tvcbf::tool {

/// One --grid: a field path and its values (YAML texts, as --set takes them).
struct GridAxis {
  std::string path;
  std::vector<std::string> values;
};

struct SweepOptions {
  std::string file;
  std::string out_dir;
  std::vector<GridAxis> grid;
  std::uint64_t seeds = 0;
  std::optional<std::uint64_t> first_seed;
  unsigned threads = 0;  ///< 0: one per available CPU
  std::uint64_t shard_index = 0, shard_count = 1;
  std::vector<std::string> overrides;  ///< --set, applied before the grid point's
  bool resume = false;
  bool quiet = false;
};

struct SweepMergeOptions {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool quiet = false;
};

/// "PATH=V1,V2,...": values split at commas outside brackets and quotes
/// ("robot.u_max=[1, 1],[2, 2]" has two values). Throws BatchUsageError
/// (naming the text) for a missing path, '=' or value, or an empty value.
GridAxis ParseGrid(const std::string& text);

/// --shard slurm: i/n from the environment (SLURM_ARRAY_TASK_ID,
/// SLURM_ARRAY_TASK_COUNT, SLURM_ARRAY_TASK_MIN). Throws BatchUsageError
/// naming the variable when one is missing or not an integer.
std::pair<std::uint64_t, std::uint64_t> SlurmShard();

/// Runs one grid point x seed; the default (empty) is sim::RunScenario. A
/// runner that throws makes that run a recorded failure.
using SweepRunner = std::function<sim::RunResult(const sim::Scenario&)>;

/// The sweep. Returns kExitOk, or kExitFailure when a run failed or a file
/// cannot be written; throws BatchUsageError for bad options.
int RunSweep(const SweepOptions& options, const SweepRunner& runner = {});
int RunSweepMerge(const SweepMergeOptions& options);

Command AddSweepCommand(CLI::App& app);

}  // namespace tvcbf::tool
