#pragma once
// `tvcbf batch FILE --seeds N --out DIR [--first-seed S] [--threads T]
//  [--shard i/n] [--set path=value ...] [--quiet]`: runs a scenario for the
// seeds S .. S+N-1 (S: the scenario's seed unless --first-seed) on T threads
// and writes
//   DIR/runs.jsonl     one summary.json object per line and run (written as
//                      runs finish, so a killed batch keeps what it ran;
//                      rewritten in seed order at the end),
//   DIR/batch.json     the statistics over the runs (collision rate with its
//                      Wilson interval, quantiles, collided seeds, ...),
//   DIR/scenario.yaml  the scenario as run (overrides applied, seed = S).
// `--shard i/n` runs only the seeds whose index (seed - S) % n == i.
//
// `tvcbf batch merge DIR... [--out DIR]` merges batch directories of the same
// scenario (e.g. the shards of one batch) into one, with batch.json computed
// exactly as for a single batch. Formats: docs/cli.md ("tvcbf batch").

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tvcbf/command.h"

namespace tvcbf::tool {

struct BatchOptions {
  std::string file;
  std::string out_dir;
  std::uint64_t seeds = 0;                ///< number of seeds (>= 1)
  std::optional<std::uint64_t> first_seed;  ///< default: the scenario's seed
  unsigned threads = 0;                   ///< 0: one per available CPU
  std::uint64_t shard_index = 0, shard_count = 1;
  std::vector<std::string> overrides;
  bool quiet = false;  ///< no progress and no summary line
};

struct BatchMergeOptions {
  std::vector<std::string> dirs;
  std::string out_dir;  ///< empty: print the merged batch.json to stdout
  bool quiet = false;
};

Command AddBatchCommand(CLI::App& app);

/// Run the commands; return the exit code (kExitUsage for bad input).
int RunBatchCommand(const BatchOptions& options);
int RunBatchMergeCommand(const BatchMergeOptions& options);

// ---- The pieces, exposed for tests.

struct Interval {
  double lo = 0, hi = 0;
};
/// Wilson score interval of a binomial proportion k / n (n >= 1, k <= n),
/// clamped to [0, 1]; exactly 0 at k = 0 and 1 at k = n.
Interval WilsonInterval(std::uint64_t k, std::uint64_t n, double z = 1.96);

/// The q-quantile (q in [0, 1]) of sorted values by linear interpolation
/// between order statistics (R type 7, numpy's default). Empty: NaN.
double Quantile(const std::vector<double>& sorted, double q);

/// "i/n" with integers 0 <= i < n. Returns false (and leaves the outputs
/// alone) if the text is not of that form.
bool ParseShard(const std::string& text, std::uint64_t* index, std::uint64_t* count);

/// Checks one runs.jsonl record for the fields the statistics use; returns
/// an empty string or the problem ("min_distance must be a number or null,
/// got \"x\"").
std::string CheckRunRecord(const nlohmann::ordered_json& run);

/// The statistics of batch.json over run records (summary.json objects),
/// which must be sorted by seed, distinct and valid (CheckRunRecord): runs,
/// collisions, collision_rate, collision_rate_ci95, goal_reached_rate,
/// relaxed_tick_fraction_mean, quantiles, collided_seeds. Non-finite and
/// null values are left out of quantiles and means; a statistic without
/// values is null.
nlohmann::ordered_json BatchStatistics(const std::vector<nlohmann::ordered_json>& runs);

}  // namespace tvcbf::tool
