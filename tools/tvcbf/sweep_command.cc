#include "tvcbf/sweep_command.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tvcbf/batch_files.h"
#include "tvcbf/batch_progress.h"
#include "tvcbf/batch_runner.h"
#include "tvcbf/batch_statistics.h"
#include "tvcbf/common/statistics.h"
#include "tvcbf/io/atomic_file.h"
#include "tvcbf/io/run_output.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/run.h"

namespace tvcbf::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr const char* kPrefix = "tvcbf sweep: ";

// The grid's points in row-major order (the last axis fastest): per point,
// the value index on every axis.
std::vector<std::vector<size_t>> Points(const std::vector<GridAxis>& grid) {
  std::vector<std::vector<size_t>> points = {{}};
  for (const GridAxis& axis : grid) {
    std::vector<std::vector<size_t>> next;
    for (const auto& p : points) {
      for (size_t v = 0; v < axis.values.size(); ++v) {
        next.push_back(p);
        next.back().push_back(v);
      }
    }
    points = std::move(next);
  }
  return points;
}

// FNV-1a (64 bit) of a file's bytes, as 16 hex digits: the scenario's
// identity in sweep.json (the same file reached by another path is the same
// sweep; an edited file is not).
std::string FileHash(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw BatchUsageError(std::string(kPrefix) + "cannot read " + file);
  std::uint64_t h = 14695981039346656037ull;
  char buf[1 << 14];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// The sweep's definition, as sweep.json holds it (shards of one sweep share it).
ordered_json Definition(const std::string& file, const std::vector<std::string>& set, const std::vector<GridAxis>& grid,
                        std::uint64_t first, std::uint64_t count) {
  ordered_json d;
  d["file"] = file;
  d["file_fnv1a"] = FileHash(file);
  d["set"] = set;
  d["grid"] = ordered_json::array();
  for (const GridAxis& a : grid) d["grid"].push_back({{"path", a.path}, {"values", a.values}});
  d["seeds"] = {{"first", first}, {"count", count}};
  return d;
}

// What makes two definitions different sweeps ("" if they are one sweep): the
// scenario file's content, --set, --grid or the seeds. The file's path is not
// compared (shards may reach the file by different paths).
std::string SweepDifference(const ordered_json& a, const ordered_json& b) {
  if (a.at("file_fnv1a") != b.at("file_fnv1a")) {
    return "the scenario file's content differs (" + a["file"].get<std::string>() + " " + a["file_fnv1a"].get<std::string>() +
           " vs " + b["file"].get<std::string>() + " " + b["file_fnv1a"].get<std::string>() + ")";
  }
  if (a.at("set") != b.at("set")) return "--set differs (" + a["set"].dump() + " vs " + b["set"].dump() + ")";
  if (a.at("grid") != b.at("grid")) return "--grid differs (" + a["grid"].dump() + " vs " + b["grid"].dump() + ")";
  if (a.at("seeds") != b.at("seeds")) return "the seeds differ (" + a["seeds"].dump() + " vs " + b["seeds"].dump() + ")";
  return "";
}

std::vector<GridAxis> GridOf(const ordered_json& def) {
  std::vector<GridAxis> grid;
  for (const auto& a : def.at("grid")) grid.push_back({a.at("path").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
  return grid;
}

// One runs.jsonl record: its line and its key.
struct Record {
  std::uint64_t point = 0, seed = 0;
  bool failed = false;
  std::string line;
};

std::string Fmt(const ordered_json& v) {
  if (!v.is_number()) return "";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.9g", v.get<double>());
  return buf;
}

// A CSV field: quoted when it holds a comma, a quote or a newline.
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Calls f(point, successful runs, failed count) for every grid point, in order,
// over the records (sorted by point, seed).
template <typename F>
void ForEachPoint(size_t num_points, const std::vector<Record>& records, F f) {
  size_t r = 0;
  for (size_t p = 0; p < num_points; ++p) {
    std::vector<ordered_json> runs;
    std::uint64_t failed = 0;
    for (; r < records.size() && records[r].point == p; ++r) {
      if (records[r].failed) {
        ++failed;
      } else {
        runs.push_back(ordered_json::parse(records[r].line));
      }
    }
    f(p, runs, failed);
  }
}

// sweep.csv: one row per grid point over the records (sorted by point, seed).
std::string SweepCsv(const std::vector<GridAxis>& grid, const std::vector<Record>& records) {
  static const char* kQuantiles[] = {"min", "p05", "median", "p95", "max"};
  static const std::pair<const char*, double> kLevels[] = {{"min", 0}, {"p05", 0.05}, {"median", 0.5}, {"p95", 0.95}, {"max", 1}};
  const char* metrics[] = {"min_distance", "min_h_true", "step_time_us_median", "time_to_goal", "max_abs_y"};
  std::ostringstream out;
  for (const GridAxis& a : grid) out << CsvField(a.path) << ",";
  out << "runs,failed,collisions,collision_rate,collision_ci95_lo,collision_ci95_hi,unsafe_runs,unsafe_rate,"
         "unsafe_ci95_lo,unsafe_ci95_hi";
  for (const char* m : metrics) {
    for (const char* q : kQuantiles) out << "," << m << "_" << q;
  }
  out << "\n";
  const auto points = Points(grid);
  ForEachPoint(points.size(), records, [&](size_t p, const std::vector<ordered_json>& runs, std::uint64_t failed) {
    for (size_t a = 0; a < grid.size(); ++a) out << CsvField(grid[a].values[points[p][a]]) << ",";
    const ordered_json s = BatchStatistics(runs);
    const auto ci = [&](const char* key, int i) { return s[key].is_array() ? Fmt(s[key][i]) : ""; };
    out << s["runs"].get<std::uint64_t>() << "," << failed << "," << s["collisions"].get<std::uint64_t>() << ","
        << Fmt(s["collision_rate"]) << "," << ci("collision_rate_ci95", 0) << "," << ci("collision_rate_ci95", 1) << ","
        << s["unsafe_runs"].get<std::uint64_t>() << "," << Fmt(s["unsafe_rate"]) << "," << ci("unsafe_rate_ci95", 0)
        << "," << ci("unsafe_rate_ci95", 1);
    for (const char* m : metrics) {
      std::vector<double> v;
      const std::string key = m;
      for (const ordered_json& run : runs) {
        const ordered_json& x = key == "step_time_us_median" ? run["step_time_us"]["median"] : run.value(key, ordered_json());
        if (x.is_number() && std::isfinite(x.get<double>())) v.push_back(x.get<double>());
      }
      std::sort(v.begin(), v.end());
      for (const auto& [name, level] : kLevels) {
        (void)name;
        out << "," << (v.empty() ? std::string() : Fmt(tvcbf::QuantileOfSorted(v, level)));
      }
    }
    out << "\n";
  });
  return out.str();
}

// points.jsonl: one line per grid point, {"point", "grid", "failed", "statistics"}
// with the statistics of batch.json (BatchStatistics) over the point's runs.
std::string PointsJsonl(const std::vector<GridAxis>& grid, const std::vector<Record>& records) {
  const auto points = Points(grid);
  std::string out;
  ForEachPoint(points.size(), records, [&](size_t p, const std::vector<ordered_json>& runs, std::uint64_t failed) {
    ordered_json line;
    line["point"] = p;
    ordered_json g = ordered_json::object();
    for (size_t a = 0; a < grid.size(); ++a) g[grid[a].path] = grid[a].values[points[p][a]];
    line["grid"] = g;
    line["failed"] = failed;
    line["statistics"] = BatchStatistics(runs);
    out += line.dump() + "\n";
  });
  return out;
}

// sweep.json: the definition, the shard and the counts.
ordered_json SweepJson(ordered_json def, std::uint64_t index, std::uint64_t count, const std::vector<Record>& records,
                       std::uint64_t points) {
  def["points"] = points;
  def["shard"] = std::to_string(index) + "/" + std::to_string(count);
  std::uint64_t failed = 0;
  for (const Record& r : records) failed += r.failed;
  def["runs"] = records.size();
  def["failed"] = failed;
  return def;
}

void SortRecords(std::vector<Record>* records) {
  std::sort(records->begin(), records->end(),
            [](const Record& a, const Record& b) { return a.point != b.point ? a.point < b.point : a.seed < b.seed; });
}

// Writes runs.jsonl (sorted), sweep.json, sweep.csv and points.jsonl: the same bytes for
// the same definition, shard and records, whichever command wrote them.
void WriteSweep(const fs::path& dir, const ordered_json& def, std::uint64_t index, std::uint64_t count,
                std::vector<Record> records) {
  SortRecords(&records);
  std::string runs;
  for (const Record& r : records) runs += r.line + "\n";
  const std::vector<GridAxis> grid = GridOf(def);
  io::WriteFileAtomic(dir / "runs.jsonl", runs);
  io::WriteFileAtomic(dir / "sweep.json", Pretty(SweepJson(def, index, count, records, Points(grid).size())) + "\n");
  io::WriteFileAtomic(dir / "sweep.csv", SweepCsv(grid, records));
  io::WriteFileAtomic(dir / "points.jsonl", PointsJsonl(grid, records));
}

// Parses one runs.jsonl line; false if it is not a record of this sweep.
bool ParseRecord(const std::string& line, std::uint64_t num_points, Record* r) {
  ordered_json j;
  try {
    j = ordered_json::parse(line);
  } catch (const std::exception&) {
    return false;
  }
  if (!j.is_object() || !j.contains("point") || !j["point"].is_number_unsigned() || !j.contains("seed") ||
      !j["seed"].is_number_unsigned()) {
    return false;
  }
  r->point = j["point"].get<std::uint64_t>();
  r->seed = j["seed"].get<std::uint64_t>();
  r->failed = j.contains("error");
  r->line = line;
  if (!r->failed && !CheckRunRecord(j).empty()) return false;
  return r->point < num_points;
}

ordered_json ReadJsonFile(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw BatchUsageError(std::string(kPrefix) + "cannot read " + file.string());
  try {
    return ordered_json::parse(in);
  } catch (const std::exception& e) {
    throw BatchUsageError(std::string(kPrefix) + file.string() + ": not valid JSON: " + e.what());
  }
}

// The definition part of a sweep.json (without shard and counts).
ordered_json DefinitionOf(const ordered_json& sweep) {
  ordered_json d;
  for (const char* k : {"file", "file_fnv1a", "set", "grid", "seeds"}) {
    if (!sweep.contains(k)) {
      throw BatchUsageError(std::string(kPrefix) + "sweep.json has no \"" + k +
                            "\" (not a sweep directory, or one written by an older tvcbf sweep: run it again into a new --out)");
    }
    d[k] = sweep[k];
  }
  return d;
}

}  // namespace

GridAxis ParseGrid(const std::string& text) {
  const std::string where = std::string(kPrefix) + "--grid " + text + ": ";
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw BatchUsageError(where + "expected PATH=V1,V2,..., e.g. controller.k=0,1,2");
  }
  GridAxis a;
  a.path = text.substr(0, eq);
  int depth = 0;
  char quote = 0;
  std::string cur;
  for (size_t i = eq + 1; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ',';
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      const auto b = cur.find_first_not_of(' '), e = cur.find_last_not_of(' ');
      if (b == std::string::npos) throw BatchUsageError(where + "empty value (values are separated by commas)");
      a.values.push_back(cur.substr(b, e - b + 1));
      cur.clear();
      continue;
    }
    if (i < text.size()) cur += c;
  }
  if (quote || depth != 0) throw BatchUsageError(where + "unbalanced brackets or quotes");
  return a;
}

std::pair<std::uint64_t, std::uint64_t> SlurmShard() {
  const auto get = [](const char* name, bool required, std::uint64_t fallback) {
    const char* v = std::getenv(name);
    if (!v) {
      if (required) {
        throw BatchUsageError(std::string(kPrefix) + "--shard slurm: " + name +
                              " is not set (run inside an sbatch --array job, docs/cluster.md)");
      }
      return fallback;
    }
    const auto n = ParseUnsigned(v);
    if (!n) throw BatchUsageError(std::string(kPrefix) + "--shard slurm: " + name + " must be an integer, got " + v);
    return *n;
  };
  const std::uint64_t id = get("SLURM_ARRAY_TASK_ID", true, 0);
  const std::uint64_t count = get("SLURM_ARRAY_TASK_COUNT", true, 0);
  const std::uint64_t min = get("SLURM_ARRAY_TASK_MIN", false, 0);
  if (id < min || count == 0 || id - min >= count) {
    throw BatchUsageError(std::string(kPrefix) + "--shard slurm: SLURM_ARRAY_TASK_ID " + std::to_string(id) +
                          " is not in [SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_MIN + SLURM_ARRAY_TASK_COUNT) = [" +
                          std::to_string(min) + ", " + std::to_string(min + count) +
                          ") (use a contiguous array, e.g. --array=0-15)");
  }
  return {id - min, count};
}

int RunSweep(const SweepOptions& o, const SweepRunner& runner) {
  const std::string prefix = kPrefix;
  if (o.grid.empty()) throw BatchUsageError(prefix + "at least one --grid PATH=V1,V2,... is required");
  if (o.seeds == 0) throw BatchUsageError(prefix + "--seeds must be an integer >= 1, got 0");
  if (o.shard_count == 0 || o.shard_index >= o.shard_count) {
    throw BatchUsageError(prefix + "--shard must be i/n with integers 0 <= i < n, got " + std::to_string(o.shard_index) +
                          "/" + std::to_string(o.shard_count));
  }
  if (o.threads > kMaxThreads) {
    throw BatchUsageError(prefix + "--threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                          std::to_string(o.threads));
  }
  std::set<std::string> paths;
  for (const GridAxis& a : o.grid) {
    if (a.values.empty()) throw BatchUsageError(prefix + "--grid " + a.path + ": no values");
    if (!paths.insert(a.path).second) throw BatchUsageError(prefix + "--grid " + a.path + " is given twice");
    if (a.path == "seed") throw BatchUsageError(prefix + "--grid seed: use --seeds / --first-seed for the seeds");
  }
  // Every point's scenario, validated as `tvcbf run --set` validates it.
  const auto points = Points(o.grid);
  std::vector<sim::Scenario> scenarios;
  scenarios.reserve(points.size());
  for (const auto& p : points) {
    std::vector<std::string> sets = o.overrides;
    for (size_t a = 0; a < o.grid.size(); ++a) sets.push_back(o.grid[a].path + "=" + o.grid[a].values[p[a]]);
    try {
      scenarios.push_back(io::LoadScenario(o.file, sets));
    } catch (const io::ScenarioError& e) {
      std::string point;
      for (size_t a = 0; a < o.grid.size(); ++a) point += (a ? ", " : "") + o.grid[a].path + "=" + o.grid[a].values[p[a]];
      throw BatchUsageError(prefix + "grid point " + point + ": " + e.what());
    }
  }
  const std::uint64_t s0 = o.first_seed ? *o.first_seed : scenarios.front().seed;
  if (o.seeds - 1 > std::numeric_limits<std::uint64_t>::max() - s0) {
    throw BatchUsageError(prefix + "--seeds " + std::to_string(o.seeds) + " from seed " + std::to_string(s0) +
                          " goes past the largest seed 2^64 - 1");
  }
  const std::uint64_t P = points.size();
  if (o.seeds > std::numeric_limits<std::uint64_t>::max() / P) {
    throw BatchUsageError(prefix + "--seeds " + std::to_string(o.seeds) + " x " + std::to_string(P) +
                          " grid points is more runs than 2^64 - 1");
  }
  const ordered_json def = Definition(o.file, o.overrides, o.grid, s0, o.seeds);
  MakeOutDir(o.out_dir, prefix);
  const fs::path dir(o.out_dir);
  const fs::path runs_file = dir / "runs.jsonl";

  // Resume: the records of this sweep and shard already in runs.jsonl.
  std::vector<Record> records;
  std::set<std::pair<std::uint64_t, std::uint64_t>> have;
  if (o.resume && fs::exists(dir / "sweep.json")) {
    const ordered_json old = ReadJsonFile(dir / "sweep.json");
    const std::string difference = SweepDifference(DefinitionOf(old), def);
    if (!difference.empty()) {
      throw BatchUsageError(prefix + "--resume: " + (dir / "sweep.json").string() + " is a different sweep: " +
                            difference + "; use another --out");
    }
    const std::string shard = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
    if (old.value("shard", std::string()) != shard) {
      throw BatchUsageError(prefix + "--resume: " + (dir / "sweep.json").string() + " is shard " +
                            old.value("shard", std::string("?")) + ", not " + shard);
    }
    std::ifstream in(runs_file);
    std::string line;
    while (std::getline(in, line)) {
      Record r;
      if (!ParseRecord(line, P, &r)) continue;  // e.g. the line a kill cut short
      if (r.failed) continue;                   // a failed run is run again
      if (have.insert({r.point, r.seed}).second) records.push_back(std::move(r));
    }
  }
  // The definition first (a resume needs it even if this process is killed).
  try {
    io::WriteFileAtomic(dir / "sweep.json", Pretty(SweepJson(def, o.shard_index, o.shard_count, records, P)) + "\n");
    std::string kept;
    for (const Record& r : records) kept += r.line + "\n";
    io::WriteFileAtomic(runs_file, kept);
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }

  // The jobs of this shard not yet run.
  std::vector<std::uint64_t> jobs;
  for (std::uint64_t j = o.shard_index; j < P * o.seeds; j += o.shard_count) {
    if (!have.count({j / o.seeds, s0 + j % o.seeds})) jobs.push_back(j);
  }
  const unsigned requested = o.threads > 0 ? o.threads : AvailableCpus();
  const unsigned threads = static_cast<unsigned>(std::max<std::uint64_t>(1, std::min<std::uint64_t>(requested, jobs.size())));
  std::FILE* out = std::fopen(runs_file.c_str(), "a");
  if (!out) {
    std::cerr << prefix << "cannot write " << runs_file.string() << "\n";
    return kExitFailure;
  }
  const Clock::time_point start = Clock::now();
  std::mutex mutex;
  BatchProgress progress(jobs.size(), !o.quiet, "sweep");
  std::uint64_t finished = 0;
  bool write_failed = false;
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const size_t k = next.fetch_add(1);
      if (k >= jobs.size()) return;
      const std::uint64_t p = jobs[k] / o.seeds, seed = s0 + jobs[k] % o.seeds;
      ordered_json rec;
      rec["point"] = p;
      rec["grid"] = ordered_json::object();
      for (size_t a = 0; a < o.grid.size(); ++a) rec["grid"][o.grid[a].path] = o.grid[a].values[points[p][a]];
      bool failed = false;
      try {
        sim::Scenario s = scenarios[p];
        s.seed = seed;
        const sim::RunResult r = runner ? runner(s) : sim::RunScenario(s);
        const ordered_json summary = io::SummaryToJson(r.summary, s.description);
        for (auto it = summary.begin(); it != summary.end(); ++it) rec[it.key()] = it.value();
      } catch (const std::exception& e) {  // recorded and counted, never dropped
        rec["seed"] = seed;
        rec["error"] = e.what();
        failed = true;
      }
      std::string line = Compact(rec);
      std::lock_guard<std::mutex> lock(mutex);
      if (std::fputs(line.c_str(), out) < 0 || std::fputc('\n', out) == EOF || std::fflush(out) != 0) write_failed = true;
      records.push_back({p, seed, failed, std::move(line)});
      progress.Tick(++finished);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  progress.Finish();
  const bool closed = std::fclose(out) == 0;
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (write_failed || !closed) {
    std::cerr << prefix << "cannot write " << runs_file.string() << "\n";
    return kExitFailure;
  }
  try {
    WriteSweep(dir, def, o.shard_index, o.shard_count, records);
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }
  std::uint64_t failed = 0, collisions = 0;
  for (const Record& r : records) {
    failed += r.failed;
    if (!r.failed && ordered_json::parse(r.line).value("collided", false)) ++collisions;
  }
  if (!o.quiet) {
    std::printf("%s: %llu grid point%s x %llu seed%s%s: %zu runs (%llu this time, %llu failed), %llu collisions; "
                "%.3g s, %.1f runs/s on %u thread%s\n",
                o.file.c_str(), static_cast<unsigned long long>(P), P == 1 ? "" : "s",
                static_cast<unsigned long long>(o.seeds), o.seeds == 1 ? "" : "s", o.shard_count > 1 ? (", shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)).c_str() : "",
                records.size(), static_cast<unsigned long long>(jobs.size()), static_cast<unsigned long long>(failed),
                static_cast<unsigned long long>(collisions), wall, wall > 0 ? static_cast<double>(jobs.size()) / wall : 0.0,
                threads, threads == 1 ? "" : "s");
  }
  if (failed > 0) {
    std::cerr << prefix << failed << " run" << (failed == 1 ? "" : "s") << " failed (their errors are in "
              << runs_file.string() << ")\n";
    return kExitFailure;
  }
  return kExitOk;
}

int RunSweepMerge(const SweepMergeOptions& o) {
  const std::string prefix = std::string(kPrefix) + "merge: ";
  if (o.dirs.empty()) throw BatchUsageError(prefix + "at least one DIR is required");
  if (o.out_dir.empty()) throw BatchUsageError(prefix + "--out DIR is required");
  ordered_json def;
  std::vector<Record> records;
  std::set<std::pair<std::uint64_t, std::uint64_t>> have;
  std::uint64_t P = 0;
  for (const std::string& d : o.dirs) {
    const ordered_json sweep = ReadJsonFile(fs::path(d) / "sweep.json");
    const ordered_json this_def = DefinitionOf(sweep);
    if (def.is_null()) {
      def = this_def;
      P = Points(GridOf(def)).size();
    } else if (const std::string difference = SweepDifference(def, this_def); !difference.empty()) {
      throw BatchUsageError(prefix + d + " is a shard of a different sweep than " + o.dirs.front() + ": " + difference);
    }
    std::ifstream in(fs::path(d) / "runs.jsonl");
    if (!in) throw BatchUsageError(prefix + "cannot read " + (fs::path(d) / "runs.jsonl").string());
    std::string line;
    size_t n = 0;
    while (std::getline(in, line)) {
      ++n;
      Record r;
      if (!ParseRecord(line, P, &r)) {
        throw BatchUsageError(prefix + (fs::path(d) / "runs.jsonl").string() + ":" + std::to_string(n) +
                              ": not a run record of this sweep");
      }
      if (!have.insert({r.point, r.seed}).second) {
        throw BatchUsageError(prefix + "the run of point " + std::to_string(r.point) + ", seed " + std::to_string(r.seed) +
                              " is in more than one shard");
      }
      records.push_back(std::move(r));
    }
  }
  const std::uint64_t total = P * def["seeds"]["count"].get<std::uint64_t>();
  if (records.size() != total) {
    throw BatchUsageError(prefix + "the shards hold " + std::to_string(records.size()) + " of the sweep's " +
                          std::to_string(total) + " runs (a shard missing or unfinished? resume it with --resume)");
  }
  MakeOutDir(o.out_dir, prefix);
  try {
    WriteSweep(fs::path(o.out_dir), def, 0, 1, records);
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }
  if (!o.quiet) std::printf("merged %zu shards: %zu runs into %s\n", o.dirs.size(), records.size(), o.out_dir.c_str());
  return kExitOk;
}

Command AddSweepCommand(CLI::App& app) {
  struct State {
    SweepOptions run;
    SweepMergeOptions merge;
    std::vector<std::string> grids;
    std::string seeds, first_seed, threads, shard;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand("sweep", "Run a scenario over a grid of settings x seeds; write runs.jsonl, sweep.csv to --out");
  sub->add_option("file", st->run.file, "Scenario file (YAML, docs/scenarios.md); required")->type_name("FILE");
  CLI::Option* grid = sub->add_option("--grid", st->grids, "A grid axis: PATH=V1,V2,... (YAML values); repeatable")
                          ->allow_extra_args(false)
                          ->type_name("PATH=V1,V2,...");
  CLI::Option* seeds = sub->add_option("--seeds", st->seeds, "Seeds per grid point N: S .. S+N-1 (required)")->type_name("N");
  CLI::Option* out = sub->add_option("--out", st->run.out_dir, "Output directory (created if missing; required)")->type_name("DIR");
  CLI::Option* first = sub->add_option("--first-seed", st->first_seed, "First seed S (default: the scenario's seed)")->type_name("S");
  CLI::Option* threads =
      sub->add_option("--threads", st->threads, "Worker threads (default: one per CPU available to the process)")->type_name("T");
  CLI::Option* shard = sub->add_option("--shard", st->shard,
                                       "i/n: run only the jobs j with j % n == i (j = point x N + seed index); "
                                       "'slurm': i, n from SLURM_ARRAY_TASK_ID / _COUNT")
                           ->type_name("i/n|slurm");
  CLI::Option* set = sub->add_option("--set", st->run.overrides, "Override a field for every point: path=value; repeatable")
                         ->allow_extra_args(false)
                         ->type_name("PATH=VALUE");
  CLI::Option* resume = sub->add_flag("--resume", st->run.resume, "Keep the finished runs in DIR/runs.jsonl; run the rest");
  CLI::Option* quiet = sub->add_flag("--quiet", st->run.quiet, "No progress on stderr and no summary line on stdout");
  sub->footer("Subcommand: 'tvcbf sweep merge DIR... --out DIR' joins the shards of a sweep (docs/cluster.md).");
  auto* merge = sub->add_subcommand("merge", "Join the shards of one sweep into one directory");
  merge->add_option("dirs", st->merge.dirs, "Shard directories (each with sweep.json, runs.jsonl)")->required()->type_name("DIR");
  merge->add_option("--out", st->merge.out_dir, "Output directory (required)")->type_name("DIR");
  merge->add_flag("--quiet", st->merge.quiet, "Do not print the summary line");

  return Command{sub, [st, merge, grid, seeds, out, first, threads, shard, set, resume, quiet] {
                   if (merge->parsed()) {
                     for (const CLI::Option* opt : {grid, seeds, out, first, threads, shard, set, resume, quiet}) {
                       if (opt->count() > 0) {
                         std::cerr << "tvcbf sweep merge: " << opt->get_name()
                                   << " is an option of 'tvcbf sweep', not of 'tvcbf sweep merge'\n";
                         return kExitUsage;
                       }
                     }
                     try {
                       return RunSweepMerge(st->merge);
                     } catch (const BatchUsageError& e) {
                       std::cerr << e.what() << "\n";
                       return kExitUsage;
                     }
                   }
                   SweepOptions o = st->run;
                   auto fail = [&](const std::string& message) {
                     std::cerr << kPrefix << message << "\nRun 'tvcbf sweep --help' for more information.\n";
                     return kExitUsage;
                   };
                   if (o.file.empty()) return fail("FILE is required (the scenario file)");
                   if (grid->count() == 0) return fail("at least one --grid PATH=V1,V2,... is required");
                   if (seeds->count() == 0) return fail("--seeds is required");
                   if (out->count() == 0) return fail("--out is required");
                   const std::string counts =
                       ParseSeedsAndThreads(st->seeds, first->count() > 0 ? &st->first_seed : nullptr,
                                            threads->count() > 0 ? &st->threads : nullptr, &o.seeds, &o.first_seed, &o.threads);
                   if (!counts.empty()) return fail(counts);
                   try {
                     for (const std::string& g : st->grids) o.grid.push_back(ParseGrid(g));
                     if (shard->count() > 0) {
                       if (st->shard == "slurm") {
                         std::tie(o.shard_index, o.shard_count) = SlurmShard();
                       } else if (!ParseShard(st->shard, &o.shard_index, &o.shard_count)) {
                         return fail("--shard must be i/n with integers 0 <= i < n (e.g. 0/4) or slurm, got " + st->shard);
                       }
                     }
                     return RunSweep(o);
                   } catch (const BatchUsageError& e) {
                     std::cerr << e.what() << "\n";
                     return kExitUsage;
                   }
                 }};
}

}  // namespace tvcbf::tool
