#pragma once
// The files of a batch directory, shared by `tvcbf batch` (batch_runner.h)
// and `tvcbf batch merge` (batch_merge.h): batch.json's layout, the text of
// runs.jsonl, the summary line, and the JSON text of both. Formats:
// docs/cli.md ("tvcbf batch").

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tvcbf::tool {

/// A number for JSON: non-finite values become null.
nlohmann::ordered_json Num(double v);

/// Compact / indented JSON text; invalid UTF-8 in strings is replaced rather
/// than thrown on.
std::string Compact(const nlohmann::ordered_json& j);
std::string Pretty(const nlohmann::ordered_json& j);

/// A value for an error message, shortened (to 80 characters).
std::string Describe(const nlohmann::ordered_json& j);

/// The seed range of a batch and the shard of it in runs.jsonl (no shard:
/// an arbitrary subset, from merging).
struct SeedSet {
  std::uint64_t first = 0, count = 0;
  bool has_shard = true;
  std::uint64_t shard_index = 0, shard_count = 1;

  bool Contains(std::uint64_t seed) const;
  /// "first..last" and ", shard i/n" if sharded.
  std::string Describe() const;
};

/// What batch.json says about the batch besides the statistics.
struct BatchMeta {
  std::string scenario, description, controller, file;
  nlohmann::ordered_json overrides = nlohmann::ordered_json::array();
  SeedSet seeds;
};

/// batch.json: the meta data, the statistics over `runs` (BatchStatistics),
/// wall_time_s and threads.
nlohmann::ordered_json BatchJson(const BatchMeta& meta, const std::vector<nlohmann::ordered_json>& runs,
                                 const nlohmann::ordered_json& wall_time_s, const nlohmann::ordered_json& threads);

/// runs.jsonl: one compact record a line.
std::string RunsJsonl(const std::vector<nlohmann::ordered_json>& runs);

/// The one-line summary of a batch.json printed on stdout.
std::string SummaryLine(const nlohmann::ordered_json& batch);

/// Creates the --out directory `dir` (and its parents); throws
/// BatchUsageError (prefix + "--out DIR: cannot create the directory...").
void MakeOutDir(const std::string& dir, const std::string& prefix);

}  // namespace tvcbf::tool
