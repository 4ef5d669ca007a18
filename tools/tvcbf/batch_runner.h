#pragma once
// Running `tvcbf batch`: the scenario for each seed of the batch (or of its
// shard) on a pool of threads, runs.jsonl written as runs finish, then
// runs.jsonl in seed order, batch.json and scenario.yaml (batch_command.h).

#include "tvcbf/batch_command.h"

namespace tvcbf::tool {

/// The largest --threads.
inline constexpr unsigned kMaxThreads = 1024;

/// Worker threads available to this process (its CPU affinity mask, which
/// cluster schedulers restrict), else the hardware's count (>= 1).
unsigned AvailableCpus();

/// Runs the batch `options` describes and prints its summary line (unless
/// quiet). Throws BatchUsageError for bad options or an unusable scenario;
/// otherwise returns the exit code (kExitUsage for a setting rejected when a
/// run is set up, kExitFailure when a run fails or a file cannot be written).
int RunBatch(const BatchOptions& options);

}  // namespace tvcbf::tool
