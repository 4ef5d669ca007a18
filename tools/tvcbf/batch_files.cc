#include "tvcbf/batch_files.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "tvcbf/batch_command.h"
#include "tvcbf/batch_statistics.h"

namespace tvcbf::tool {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

std::string Compact(const ordered_json& j) { return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace); }
std::string Pretty(const ordered_json& j) { return j.dump(2, ' ', false, ordered_json::error_handler_t::replace); }

std::string Describe(const ordered_json& j) {
  std::string s = Compact(j);
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

bool SeedSet::Contains(std::uint64_t seed) const {
  if (seed < first || seed - first >= count) return false;
  return !has_shard || (seed - first) % shard_count == shard_index;
}

std::string SeedSet::Describe() const {
  std::string s = std::to_string(first) + ".." + std::to_string(first + (count - 1));
  if (has_shard && shard_count > 1) s += ", shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count);
  return s;
}

ordered_json BatchJson(const BatchMeta& m, const std::vector<ordered_json>& runs, const ordered_json& wall_time_s,
                       const ordered_json& threads) {
  ordered_json b;
  b["scenario"] = m.scenario;
  b["description"] = m.description;
  b["controller"] = m.controller;
  b["file"] = m.file;
  b["overrides"] = m.overrides;
  b["seeds"] = {{"first", m.seeds.first}, {"count", m.seeds.count}};
  b["shard"] = m.seeds.has_shard ? ordered_json{{"index", m.seeds.shard_index}, {"count", m.seeds.shard_count}}
                                 : ordered_json(nullptr);
  const ordered_json stats = BatchStatistics(runs);
  for (auto it = stats.begin(); it != stats.end(); ++it) b[it.key()] = it.value();
  b["wall_time_s"] = wall_time_s;
  b["threads"] = threads;
  return b;
}

std::string RunsJsonl(const std::vector<ordered_json>& runs) {
  std::string text;
  for (const ordered_json& r : runs) text += Compact(r) + "\n";
  return text;
}

namespace {

// "%.3f" of a JSON number, "n/a" for null.
std::string F(const ordered_json& j, const char* fmt = "%.3f", double scale = 1.0) {
  if (!j.is_number()) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, j.get<double>() * scale);
  return buf;
}

}  // namespace

std::string SummaryLine(const ordered_json& b) {
  std::ostringstream s;
  s << b["scenario"].get<std::string>() << " (" << b["controller"].get<std::string>() << "), " << b["runs"]
    << " runs: " << b["collisions"] << " collided (" << F(b["collision_rate"], "%.1f", 100) << " %";
  if (b["collision_rate_ci95"].is_array()) {
    s << ", 95 % CI " << F(b["collision_rate_ci95"][0], "%.1f", 100) << "-"
      << F(b["collision_rate_ci95"][1], "%.1f", 100) << " %";
  }
  const ordered_json& md = b["quantiles"]["min_distance"];
  s << "), min distance median " << F(md["median"]) << " m (min " << F(md["min"]) << " m), goal reached "
    << F(b["goal_reached_rate"], "%.1f", 100) << " %, relaxed ticks " << F(b.value("relaxed_tick_fraction_mean", ordered_json()), "%.1f", 100)
    << " % (mean)";
  return s.str();
}

void MakeOutDir(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw BatchUsageError(prefix + "--out " + dir + ": cannot create the directory" + (ec ? ": " + ec.message() : ""));
  }
}

}  // namespace tvcbf::tool
