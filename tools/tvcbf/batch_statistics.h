#pragma once
// The statistics of batch.json over the runs of a batch (its runs.jsonl
// records, i.e. summary.json objects), computed alike by `tvcbf batch` and
// `tvcbf batch merge`. Quantiles and the Wilson interval are the library's
// (tvcbf/common/statistics.h).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tvcbf::tool {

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
