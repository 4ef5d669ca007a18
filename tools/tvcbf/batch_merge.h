#pragma once
// `tvcbf batch merge`: reads batch directories of the same scenario (e.g. the
// shards of one batch), checks that they agree, and writes (or prints) one
// batch with batch.json computed exactly as for a single batch
// (batch_command.h).

#include "tvcbf/batch_command.h"

namespace tvcbf::tool {

/// Merges the batches `options` names and prints the summary line (unless
/// quiet, or the merged batch.json goes to stdout). Throws BatchUsageError
/// for an unusable directory or directories that do not belong together,
/// std::runtime_error if stdout cannot be written; otherwise returns the
/// exit code (kExitFailure when a file cannot be written).
int RunMerge(const BatchMergeOptions& options);

}  // namespace tvcbf::tool
