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
//
// This file: the options and their parsing. The pieces: batch_runner.h (the
// runs on threads), batch_merge.h, batch_files.h (batch.json, runs.jsonl),
// batch_statistics.h, batch_progress.h (files are written with io/atomic_file.h).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tvcbf/command.h"
#include "tvcbf/common/check.h"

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

/// A bad command line or unusable input of either command: the entry points
/// print what() and return kExitUsage.
class BatchUsageError : public InputError {
 public:
  using InputError::InputError;
};

/// The counts `tvcbf batch` and `tvcbf sweep` share, from their texts: --seeds
/// (>= 1), --first-seed and --threads (in [1, kMaxThreads]), the last two
/// only if given. Returns "" or the message naming the option and the value.
std::string ParseSeedsAndThreads(const std::string& seeds, const std::string* first_seed, const std::string* threads,
                                 std::uint64_t* num_seeds, std::optional<std::uint64_t>* first, unsigned* num_threads);

/// "i/n" with integers 0 <= i < n. Returns false (and leaves the outputs
/// alone) if the text is not of that form. (Exposed for tests.)
bool ParseShard(const std::string& text, std::uint64_t* index, std::uint64_t* count);

}  // namespace tvcbf::tool
