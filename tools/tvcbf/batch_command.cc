#include "tvcbf/batch_command.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include <CLI/CLI.hpp>

#include "tvcbf/run_command.h"
#include "tvcbf/scenario_file.h"
#include "tvcbf/sim/planar_sim.h"

namespace tvcbf::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr unsigned kMaxThreads = 1024;

// A number for JSON: non-finite values become null.
ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

// Compact / indented JSON text; invalid UTF-8 in strings is replaced rather
// than thrown on.
std::string Compact(const ordered_json& j) { return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace); }
std::string Pretty(const ordered_json& j) { return j.dump(2, ' ', false, ordered_json::error_handler_t::replace); }

// A value for an error message, shortened.
std::string Describe(const ordered_json& j) {
  std::string s = Compact(j);
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

// A bad command line or unusable input: exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Strict unsigned decimal: digits only, no sign, no spaces, no overflow.
std::optional<std::uint64_t> ParseU64(std::string_view s) {
  if (s.empty() || s.front() < '0' || s.front() > '9') return std::nullopt;
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Worker threads available to this process (its CPU affinity mask, which
// cluster schedulers restrict), else the hardware's count.
unsigned AvailableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<unsigned>(n);
  }
  const unsigned hc = std::thread::hardware_concurrency();
  return hc > 0 ? hc : 1;
}

void WriteFileAtomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
}

void MakeOutDir(const std::string& dir, const std::string& prefix) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw UsageError(prefix + "--out " + dir + ": cannot create the directory" + (ec ? ": " + ec.message() : ""));
  }
}

std::string FormatDuration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 90) {
    std::snprintf(buf, sizeof(buf), "%.0f s", s);
  } else if (s < 90 * 60) {
    std::snprintf(buf, sizeof(buf), "%.0f min", s / 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f h", s / 3600);
  }
  return buf;
}

// ---------------------------------------------------------------- progress

// Progress on stderr. On a terminal: one line redrawn in place (bar,
// done/total, rate, ETA), at most every 100 ms. Otherwise: a plain line
// every 5 s or every 10 % of the runs, and at the end. Not thread-safe:
// the caller serialises Tick().
class Progress {
 public:
  Progress(std::uint64_t total, bool enabled)
      : total_(total), enabled_(enabled && total > 0), tty_(isatty(STDERR_FILENO) == 1), start_(Clock::now()),
        last_(start_) {}

  void Tick(std::uint64_t done) {
    if (!enabled_) return;
    const Clock::time_point now = Clock::now();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    const bool final = done >= total_;
    if (tty_) {
      if (!final && since_last < 0.1) return;
      Draw(done, now);
    } else {
      const std::uint64_t decile = done * 10 / total_;
      if (!final && since_last < 5.0 && decile == last_decile_) return;
      last_decile_ = decile;
      Print(done, now);
    }
    last_ = now;
  }

  // Ends the terminal line (after the final Tick, or on an error).
  void Finish() {
    if (enabled_ && tty_ && drawn_) std::fputs("\n", stderr);
    drawn_ = false;
  }

 private:
  double Rate(std::uint64_t done, Clock::time_point now) const {
    const double t = std::chrono::duration<double>(now - start_).count();
    return t > 0 ? static_cast<double>(done) / t : 0.0;
  }
  std::string Eta(std::uint64_t done, double rate) const {
    return rate > 0 ? FormatDuration(static_cast<double>(total_ - done) / rate) : "?";
  }

  void Draw(std::uint64_t done, Clock::time_point now) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / total_);
    const double rate = Rate(done, now);
    std::string bar(filled, '#');
    bar.append(kWidth - filled, '.');
    std::fprintf(stderr, "\rbatch [%s] %llu/%llu  %.1f runs/s  ETA %s\x1b[K", bar.c_str(),
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_), rate,
                 Eta(done, rate).c_str());
    std::fflush(stderr);
    drawn_ = true;
  }

  void Print(std::uint64_t done, Clock::time_point now) {
    const double rate = Rate(done, now);
    std::fprintf(stderr, "batch: %llu/%llu runs, %.1f runs/s, %s left\n", static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total_), rate, Eta(done, rate).c_str());
    std::fflush(stderr);
  }

  std::uint64_t total_;
  bool enabled_, tty_;
  bool drawn_ = false;
  std::uint64_t last_decile_ = 0;
  Clock::time_point start_, last_;
};

// ---------------------------------------------------------------- batch.json

// The seed range of a batch and the shard of it in runs.jsonl (null shard:
// an arbitrary subset, from merging).
struct SeedSet {
  std::uint64_t first = 0, count = 0;
  bool has_shard = true;
  std::uint64_t shard_index = 0, shard_count = 1;

  bool Contains(std::uint64_t seed) const {
    if (seed < first || seed - first >= count) return false;
    return !has_shard || (seed - first) % shard_count == shard_index;
  }
  std::string Describe() const {
    std::string s = std::to_string(first) + ".." + std::to_string(first + (count - 1));
    if (has_shard && shard_count > 1) s += ", shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count);
    return s;
  }
};

struct BatchMeta {
  std::string scenario, description, controller, file;
  ordered_json overrides = ordered_json::array();
  SeedSet seeds;
};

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

// "%.3f" of a JSON number, "n/a" for null.
std::string F(const ordered_json& j, const char* fmt = "%.3f", double scale = 1.0) {
  if (!j.is_number()) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, j.get<double>() * scale);
  return buf;
}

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
    << F(b["goal_reached_rate"], "%.1f", 100) << " %";
  return s.str();
}

// ---------------------------------------------------------------- batch run

struct Job {
  std::uint64_t seed;
  std::string line;
};

int RunBatch(const BatchOptions& o) {
  const std::string prefix = "tvcbf batch: ";
  if (o.seeds == 0) throw UsageError(prefix + "--seeds must be an integer >= 1, got 0");
  if (o.shard_count == 0 || o.shard_index >= o.shard_count) {
    throw UsageError(prefix + "--shard must be i/n with integers 0 <= i < n, got " + std::to_string(o.shard_index) +
                     "/" + std::to_string(o.shard_count));
  }
  if (o.threads > kMaxThreads) {
    throw UsageError(prefix + "--threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                     std::to_string(o.threads));
  }

  sim::Scenario scenario;
  nlohmann::json resolved;
  try {
    scenario = LoadScenario(o.file, o.overrides, &resolved);
  } catch (const ScenarioError& e) {
    throw UsageError(prefix + e.what());
  }
  const std::uint64_t s0 = o.first_seed ? *o.first_seed : scenario.seed;
  if (o.seeds - 1 > std::numeric_limits<std::uint64_t>::max() - s0) {
    throw UsageError(prefix + "--seeds " + std::to_string(o.seeds) + " from seed " + std::to_string(s0) +
                     " goes past the largest seed 2^64 - 1");
  }
  MakeOutDir(o.out_dir, prefix);

  BatchMeta meta;
  meta.scenario = scenario.name;
  meta.description = scenario.description;
  meta.controller = sim::ControllerName(scenario.controller);
  meta.file = o.file;
  for (const std::string& s : o.overrides) meta.overrides.push_back(s);
  meta.seeds = SeedSet{s0, o.seeds, true, o.shard_index, o.shard_count};

  // The jobs: seed indices shard_index, shard_index + n, ... below seeds.
  const std::uint64_t jobs =
      o.shard_index < o.seeds ? (o.seeds - 1 - o.shard_index) / o.shard_count + 1 : 0;
  const unsigned requested = o.threads > 0 ? o.threads : AvailableCpus();
  const unsigned threads =
      static_cast<unsigned>(std::max<std::uint64_t>(1, std::min<std::uint64_t>(requested, jobs)));

  const fs::path dir(o.out_dir);
  resolved["seed"] = s0;
  // A batch.json of an earlier batch in DIR would describe other runs.
  std::error_code removed;
  fs::remove(dir / "batch.json", removed);
  try {
    WriteFileAtomic(dir / "scenario.yaml", ToYaml(resolved) + "\n");
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }
  const std::string runs_file = (dir / "runs.jsonl").string();
  std::FILE* runs_out = std::fopen(runs_file.c_str(), "w");
  if (!runs_out) {
    std::cerr << prefix << "cannot write " << runs_file << "\n";
    return kExitFailure;
  }

  const Clock::time_point start = Clock::now();
  std::mutex mutex;  // guards everything below it
  std::vector<Job> done;
  done.reserve(static_cast<size_t>(std::min<std::uint64_t>(jobs, 1 << 20)));
  Progress progress(jobs, !o.quiet);
  std::exception_ptr error;
  std::uint64_t error_seed = 0;
  bool write_failed = false;

  std::atomic<std::uint64_t> next{0};
  std::atomic<bool> stop{false};
  auto worker = [&] {
    for (;;) {
      if (stop.load()) return;
      const std::uint64_t k = next.fetch_add(1);
      if (k >= jobs) return;
      const std::uint64_t seed = s0 + o.shard_index + k * o.shard_count;
      try {
        sim::Scenario s = scenario;  // each run gets its own copy (RunScenario builds all its state)
        s.seed = seed;
        const sim::RunResult r = sim::RunScenario(s);
        std::string line = Compact(SummaryToJson(r.summary, scenario.description));
        std::lock_guard<std::mutex> lock(mutex);
        if (std::fputs(line.c_str(), runs_out) < 0 || std::fputc('\n', runs_out) == EOF || std::fflush(runs_out) != 0) {
          if (!write_failed) error = std::make_exception_ptr(std::runtime_error("cannot write " + runs_file));
          write_failed = true;
          stop = true;
          return;
        }
        done.push_back({seed, std::move(line)});
        progress.Tick(done.size());
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) {
          error = std::current_exception();
          error_seed = seed;
        }
        stop = true;
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  progress.Finish();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const bool closed = std::fclose(runs_out) == 0;

  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const std::invalid_argument& e) {  // a setting rejected when the run is set up
      std::cerr << prefix << o.file << ": seed " << error_seed << ": " << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      if (write_failed) {
        std::cerr << prefix << e.what() << "\n";
      } else {
        std::cerr << prefix << "internal error in the run of seed " << error_seed << ": " << e.what() << "\n";
      }
      return kExitFailure;
    }
  }
  if (!closed) {
    std::cerr << prefix << "cannot write " << runs_file << "\n";
    return kExitFailure;
  }

  // Seed order; the statistics from the records as written (so a merge,
  // which reads them back, computes the same numbers).
  std::sort(done.begin(), done.end(), [](const Job& a, const Job& b) { return a.seed < b.seed; });
  std::vector<ordered_json> runs;
  runs.reserve(done.size());
  for (const Job& j : done) runs.push_back(ordered_json::parse(j.line));
  const ordered_json batch = BatchJson(meta, runs, Num(wall), threads);
  try {
    WriteFileAtomic(dir / "runs.jsonl", RunsJsonl(runs));
    WriteFileAtomic(dir / "batch.json", Pretty(batch) + "\n");
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }
  if (!o.quiet) {
    std::printf("%s; %.3g s, %.1f runs/s on %u thread%s\n", SummaryLine(batch).c_str(), wall,
                wall > 0 ? static_cast<double>(runs.size()) / wall : 0.0, threads, threads == 1 ? "" : "s");
  }
  return kExitOk;
}

// ---------------------------------------------------------------- merge

struct Part {
  std::string dir;
  ordered_json batch;
  nlohmann::json tree;  // scenario.yaml without its seed
  BatchMeta meta;
  std::vector<ordered_json> runs;
};

const ordered_json& Field(const ordered_json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw UsageError(where + ": missing field \"" + key + "\"");
  return *it;
}

std::uint64_t U64Field(const ordered_json& j, const char* key, const std::string& where) {
  const ordered_json& v = Field(j, key, where);
  if (!v.is_number_unsigned()) {
    throw UsageError(where + ": " + key + " must be a non-negative integer, got " + Describe(v));
  }
  return v.get<std::uint64_t>();
}

std::string StringField(const ordered_json& j, const char* key, const std::string& where) {
  const ordered_json& v = Field(j, key, where);
  if (!v.is_string()) throw UsageError(where + ": " + key + " must be a string, got " + Describe(v));
  return v.get<std::string>();
}

Part ReadPart(const std::string& dir) {
  Part p;
  p.dir = dir;
  if (!fs::is_directory(dir)) throw UsageError(dir + ": not a directory");
  const fs::path d(dir);
  const std::string batch_file = (d / "batch.json").string();
  {
    std::ifstream in(batch_file);
    if (!in) throw UsageError(batch_file + ": cannot open (not a batch directory, or the batch did not finish)");
    p.batch = ordered_json::parse(in, nullptr, false);
    if (p.batch.is_discarded() || !p.batch.is_object()) throw UsageError(batch_file + ": not a JSON object");
  }
  BatchMeta& m = p.meta;
  m.scenario = StringField(p.batch, "scenario", batch_file);
  m.description = StringField(p.batch, "description", batch_file);
  m.controller = StringField(p.batch, "controller", batch_file);
  m.file = StringField(p.batch, "file", batch_file);
  m.overrides = Field(p.batch, "overrides", batch_file);
  if (!m.overrides.is_array()) throw UsageError(batch_file + ": overrides must be an array");
  const ordered_json& seeds = Field(p.batch, "seeds", batch_file);
  if (!seeds.is_object()) throw UsageError(batch_file + ": seeds must be an object");
  m.seeds.first = U64Field(seeds, "first", batch_file + ": seeds");
  m.seeds.count = U64Field(seeds, "count", batch_file + ": seeds");
  if (m.seeds.count == 0 || m.seeds.count - 1 > std::numeric_limits<std::uint64_t>::max() - m.seeds.first) {
    throw UsageError(batch_file + ": seeds.count out of range, got " + std::to_string(m.seeds.count));
  }
  const ordered_json& shard = Field(p.batch, "shard", batch_file);
  if (shard.is_null()) {
    m.seeds.has_shard = false;
  } else if (shard.is_object()) {
    m.seeds.shard_index = U64Field(shard, "index", batch_file + ": shard");
    m.seeds.shard_count = U64Field(shard, "count", batch_file + ": shard");
    if (m.seeds.shard_index >= m.seeds.shard_count) throw UsageError(batch_file + ": shard index must be < count");
  } else {
    throw UsageError(batch_file + ": shard must be an object or null");
  }
  const std::uint64_t declared_runs = U64Field(p.batch, "runs", batch_file);

  const std::string yaml_file = (d / "scenario.yaml").string();
  try {
    p.tree = LoadYamlFile(yaml_file);
  } catch (const ScenarioError& e) {
    throw UsageError(e.what());
  }
  if (p.tree.is_object()) p.tree.erase("seed");

  const std::string runs_file = (d / "runs.jsonl").string();
  std::ifstream in(runs_file);
  if (!in) throw UsageError(runs_file + ": cannot open");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = runs_file + ":" + std::to_string(n);
    ordered_json r = ordered_json::parse(line, nullptr, false);
    if (r.is_discarded()) throw UsageError(where + ": not valid JSON");
    if (const std::string problem = CheckRunRecord(r); !problem.empty()) throw UsageError(where + ": " + problem);
    if (StringField(r, "scenario", where) != m.scenario || StringField(r, "controller", where) != m.controller) {
      throw UsageError(where + ": a run of " + r["scenario"].get<std::string>() + " (" +
                       r["controller"].get<std::string>() + "), but batch.json is of " + m.scenario + " (" +
                       m.controller + ")");
    }
    const std::uint64_t seed = r["seed"].get<std::uint64_t>();
    if (!m.seeds.Contains(seed)) {
      throw UsageError(where + ": seed " + std::to_string(seed) + " is not one of the batch's seeds (" +
                       m.seeds.Describe() + ")");
    }
    p.runs.push_back(std::move(r));
  }
  if (in.bad()) throw UsageError(runs_file + ": cannot read");
  if (p.runs.size() != declared_runs) {
    throw UsageError(runs_file + " has " + std::to_string(p.runs.size()) + " runs, but " + batch_file + " says " +
                     std::to_string(declared_runs));
  }
  return p;
}

// The first key whose value differs between two records (timing aside), or "".
std::string FirstDifference(const ordered_json& a, const ordered_json& b) {
  for (auto it = a.begin(); it != a.end(); ++it) {
    if (it.key() == "step_time_us") continue;
    const auto jt = b.find(it.key());
    if (jt == b.end()) return it.key() + ": " + Describe(it.value()) + " vs missing";
    if (*jt != it.value()) return it.key() + ": " + Describe(it.value()) + " vs " + Describe(*jt);
  }
  for (auto jt = b.begin(); jt != b.end(); ++jt) {
    if (jt.key() != "step_time_us" && !a.contains(jt.key())) return jt.key() + ": missing vs " + Describe(jt.value());
  }
  return "";
}

int RunMerge(const BatchMergeOptions& o) {
  const std::string prefix = "tvcbf batch merge: ";
  if (o.dirs.empty()) throw UsageError(prefix + "no batch directories given");
  std::vector<Part> parts;
  for (const std::string& d : o.dirs) {
    try {
      parts.push_back(ReadPart(d));
    } catch (const UsageError& e) {
      throw UsageError(prefix + e.what());
    } catch (const nlohmann::json::exception& e) {
      throw UsageError(prefix + d + ": " + e.what());
    }
  }
  const Part& p0 = parts.front();
  for (const Part& p : parts) {
    const std::string pair = p0.dir + " and " + p.dir;
    if (p.meta.scenario != p0.meta.scenario || p.meta.controller != p0.meta.controller) {
      throw UsageError(prefix + pair + " are batches of different scenarios (" + p0.meta.scenario + " with " +
                       p0.meta.controller + " vs " + p.meta.scenario + " with " + p.meta.controller + ")");
    }
    if (p.meta.overrides != p0.meta.overrides) {
      throw UsageError(prefix + pair + " have different overrides (" + Describe(p0.meta.overrides) + " vs " +
                       Describe(p.meta.overrides) + ")");
    }
    if (p.tree != p0.tree) {
      const nlohmann::json patch = nlohmann::json::diff(p0.tree, p.tree);
      const std::string path = patch.empty() ? "" : patch[0].value("path", "");
      throw UsageError(prefix + pair + " were run from different scenario files (scenario.yaml differs at " +
                       (path.empty() ? std::string("/") : path) + ")");
    }
  }

  // Union of the runs by seed; a seed in several parts must agree.
  std::map<std::uint64_t, std::pair<const ordered_json*, const Part*>> by_seed;
  for (const Part& p : parts) {
    for (const ordered_json& r : p.runs) {
      const std::uint64_t seed = r["seed"].get<std::uint64_t>();
      const auto [it, inserted] = by_seed.emplace(seed, std::make_pair(&r, &p));
      if (inserted) continue;
      if (const std::string diff = FirstDifference(*it->second.first, r); !diff.empty()) {
        throw UsageError(prefix + "seed " + std::to_string(seed) + " has different results in " +
                         it->second.second->dir + " and " + p.dir + " (" + diff + ")");
      }
    }
  }
  std::vector<ordered_json> runs;
  runs.reserve(by_seed.size());
  for (const auto& [seed, v] : by_seed) runs.push_back(*v.first);

  BatchMeta meta = p0.meta;
  std::uint64_t first = p0.meta.seeds.first, last = p0.meta.seeds.first + (p0.meta.seeds.count - 1);
  bool same_seeds = true;
  ordered_json wall = 0.0;
  for (const Part& p : parts) {
    first = std::min(first, p.meta.seeds.first);
    last = std::max(last, p.meta.seeds.first + (p.meta.seeds.count - 1));
    same_seeds = same_seeds && p.batch["seeds"] == p0.batch["seeds"] && p.batch["shard"] == p0.batch["shard"];
    const ordered_json& w = p.batch.contains("wall_time_s") ? p.batch["wall_time_s"] : ordered_json(nullptr);
    wall = wall.is_number() && w.is_number() ? ordered_json(wall.get<double>() + w.get<double>()) : ordered_json(nullptr);
  }
  meta.seeds.first = first;
  meta.seeds.count = last - first + 1;
  if (runs.size() == meta.seeds.count) {  // every seed of the range: as one unsharded batch
    meta.seeds.has_shard = true;
    meta.seeds.shard_index = 0;
    meta.seeds.shard_count = 1;
  } else if (!same_seeds) {
    meta.seeds.has_shard = false;  // a subset of the range
  }
  ordered_json batch = BatchJson(meta, runs, wall, nullptr);
  batch["merged_from"] = o.dirs;

  if (o.out_dir.empty()) {
    std::cout << Pretty(batch) << "\n";
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("cannot write stdout");
    return kExitOk;
  }
  MakeOutDir(o.out_dir, prefix);
  const fs::path dir(o.out_dir);
  nlohmann::json tree = p0.tree;
  tree["seed"] = meta.seeds.first;
  try {
    WriteFileAtomic(dir / "scenario.yaml", ToYaml(tree) + "\n");
    WriteFileAtomic(dir / "runs.jsonl", RunsJsonl(runs));
    WriteFileAtomic(dir / "batch.json", Pretty(batch) + "\n");
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }
  if (!o.quiet) std::printf("%s; merged from %zu directories\n", SummaryLine(batch).c_str(), parts.size());
  return kExitOk;
}

}  // namespace

// ---------------------------------------------------------------- statistics

Interval WilsonInterval(std::uint64_t k, std::uint64_t n, double z) {
  if (n == 0 || k > n) return {std::nan(""), std::nan("")};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1 + z2 / nn;
  const double center = (p + z2 / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  Interval iv;
  iv.lo = k == 0 ? 0.0 : std::max(0.0, center - half);
  iv.hi = k == n ? 1.0 : std::min(1.0, center + half);
  return iv;
}

double Quantile(const std::vector<double>& v, double q) {
  if (v.empty()) return std::nan("");
  const double h = static_cast<double>(v.size() - 1) * std::clamp(q, 0.0, 1.0);
  const size_t i = static_cast<size_t>(std::floor(h));
  if (i + 1 >= v.size()) return v.back();
  const double x = v[i] + (h - static_cast<double>(i)) * (v[i + 1] - v[i]);
  return std::clamp(x, v[i], v[i + 1]);  // rounding never leaves the segment: quantiles stay ordered
}

bool ParseShard(const std::string& text, std::uint64_t* index, std::uint64_t* count) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  const auto i = ParseU64(std::string_view(text).substr(0, slash));
  const auto n = ParseU64(std::string_view(text).substr(slash + 1));
  if (!i || !n || *n == 0 || *i >= *n) return false;
  *index = *i;
  *count = *n;
  return true;
}

std::string CheckRunRecord(const ordered_json& r) {
  if (!r.is_object()) return "a run must be a JSON object, got " + Describe(r);
  auto need = [&](const ordered_json& obj, const char* key, const std::string& name, auto ok,
                  const char* what) -> std::string {
    const auto it = obj.find(key);
    if (it == obj.end()) return "missing field \"" + name + "\"";
    if (!ok(*it)) return name + " must be " + what + ", got " + Describe(*it);
    return "";
  };
  auto number_or_null = [](const ordered_json& v) { return v.is_number() || v.is_null(); };
  auto non_negative_int = [](const ordered_json& v) {
    return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
  };
  auto boolean = [](const ordered_json& v) { return v.is_boolean(); };
  std::string e;
  if (!(e = need(r, "seed", "seed", [](const ordered_json& v) { return v.is_number_unsigned(); },
                 "a non-negative integer")).empty()) {
    return e;
  }
  for (const char* k : {"scenario", "controller"}) {
    if (!(e = need(r, k, k, [](const ordered_json& v) { return v.is_string(); }, "a string")).empty()) return e;
  }
  for (const char* k : {"collided", "goal_reached"}) {
    if (!(e = need(r, k, k, boolean, "true or false")).empty()) return e;
  }
  for (const char* k : {"min_distance", "min_h_true"}) {
    if (!(e = need(r, k, k, number_or_null, "a number or null")).empty()) return e;
  }
  if (!(e = need(r, "ticks", "ticks", [&](const ordered_json& v) { return non_negative_int(v) && v.get<std::uint64_t>() > 0; },
                 "an integer >= 1")).empty()) {
    return e;
  }
  if (!(e = need(r, "step_time_us", "step_time_us", [](const ordered_json& v) { return v.is_object(); }, "an object"))
           .empty()) {
    return e;
  }
  for (const char* k : {"median", "p99"}) {
    if (!(e = need(r["step_time_us"], k, std::string("step_time_us.") + k, number_or_null, "a number or null")).empty()) {
      return e;
    }
  }
  auto counts = [&](const ordered_json& v) {
    if (!v.is_object()) return false;
    for (const auto& x : v) {
      if (!non_negative_int(x)) return false;
    }
    return true;
  };
  if (!(e = need(r, "status_counts", "status_counts", counts, "an object of non-negative integers")).empty()) return e;
  return "";
}

ordered_json BatchStatistics(const std::vector<ordered_json>& runs) {
  const std::uint64_t n = runs.size();
  std::uint64_t collisions = 0, goals = 0, unsafe = 0, coverage_runs = 0;
  double relaxed_sum = 0, fallback_sum = 0, unsafe_tick_sum = 0, coverage_sum = 0;
  std::vector<double> min_distance, min_h_true, step_median, step_p99;
  ordered_json collided = ordered_json::array();
  auto add = [](std::vector<double>* v, const ordered_json& x) {
    if (x.is_number() && std::isfinite(x.get<double>())) v->push_back(x.get<double>());
  };
  for (const ordered_json& r : runs) {
    if (r["collided"].get<bool>()) {
      ++collisions;
      collided.push_back(r["seed"]);
    }
    if (r["goal_reached"].get<bool>()) ++goals;
    const double ticks = static_cast<double>(r["ticks"].get<std::uint64_t>());
    const ordered_json& sc = r["status_counts"];
    relaxed_sum += static_cast<double>(sc.value("relaxed", std::uint64_t{0})) / ticks;
    fallback_sum += static_cast<double>(sc.value("fallback", std::uint64_t{0})) / ticks;
    add(&min_distance, r["min_distance"]);
    add(&min_h_true, r["min_h_true"]);
    // min_h_true is null when it was not finite (a failed solve counts as unsafe).
    if (!r["min_h_true"].is_number() || r["min_h_true"].get<double>() < 0) ++unsafe;
    const auto uf = r.find("unsafe_tick_fraction");
    if (uf != r.end() && uf->is_number()) unsafe_tick_sum += uf->get<double>();
    const auto cov = r.find("mahalanobis_coverage");
    if (cov != r.end() && cov->is_number()) {
      coverage_sum += cov->get<double>();
      ++coverage_runs;
    }
    add(&step_median, r["step_time_us"]["median"]);
    add(&step_p99, r["step_time_us"]["p99"]);
  }
  auto quantiles = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    ordered_json q;
    static constexpr std::pair<const char*, double> kLevels[] = {
        {"min", 0.0},     {"p01", 0.01}, {"p05", 0.05}, {"p25", 0.25}, {"median", 0.5},
        {"p75", 0.75},    {"p95", 0.95}, {"p99", 0.99}, {"max", 1.0}};
    for (const auto& [name, level] : kLevels) q[name] = v.empty() ? ordered_json(nullptr) : Num(Quantile(v, level));
    return q;
  };
  const double nn = static_cast<double>(n);
  ordered_json s;
  s["runs"] = n;
  s["collisions"] = collisions;
  s["collision_rate"] = n > 0 ? Num(static_cast<double>(collisions) / nn) : ordered_json(nullptr);
  if (n > 0) {
    const Interval ci = WilsonInterval(collisions, n);
    s["collision_rate_ci95"] = ordered_json::array({Num(ci.lo), Num(ci.hi)});
  } else {
    s["collision_rate_ci95"] = nullptr;
  }
  s["goal_reached_rate"] = n > 0 ? Num(static_cast<double>(goals) / nn) : ordered_json(nullptr);
  s["relaxed_tick_fraction_mean"] = n > 0 ? Num(relaxed_sum / nn) : ordered_json(nullptr);
  s["fallback_tick_fraction_mean"] = n > 0 ? Num(fallback_sum / nn) : ordered_json(nullptr);
  s["unsafe_runs"] = unsafe;
  s["unsafe_rate"] = n > 0 ? Num(static_cast<double>(unsafe) / nn) : ordered_json(nullptr);
  if (n > 0) {
    const Interval ci = WilsonInterval(unsafe, n);
    s["unsafe_rate_ci95"] = ordered_json::array({Num(ci.lo), Num(ci.hi)});
  } else {
    s["unsafe_rate_ci95"] = nullptr;
  }
  s["unsafe_tick_fraction_mean"] = n > 0 ? Num(unsafe_tick_sum / nn) : ordered_json(nullptr);
  s["mahalanobis_coverage_mean"] =
      coverage_runs > 0 ? Num(coverage_sum / static_cast<double>(coverage_runs)) : ordered_json(nullptr);
  s["quantiles"] = {{"min_distance", quantiles(min_distance)},
                    {"min_h_true", quantiles(min_h_true)},
                    {"step_time_us_median", quantiles(step_median)},
                    {"step_time_us_p99", quantiles(step_p99)}};
  s["collided_seeds"] = collided;
  return s;
}

// ---------------------------------------------------------------- commands

int RunBatchCommand(const BatchOptions& options) {
  try {
    return RunBatch(options);
  } catch (const UsageError& e) {
    std::cerr << e.what() << "\n";
    return kExitUsage;
  }
}

int RunBatchMergeCommand(const BatchMergeOptions& options) {
  try {
    return RunMerge(options);
  } catch (const UsageError& e) {
    std::cerr << e.what() << "\n";
    return kExitUsage;
  }
}

Command AddBatchCommand(CLI::App& app) {
  struct State {
    BatchOptions run;
    BatchMergeOptions merge;
    std::string seeds, first_seed, threads, shard;
  };
  auto st = std::make_shared<State>();
  auto* sub = app.add_subcommand(
      "batch", "Run a scenario for many seeds on several threads; write runs.jsonl and batch.json to --out");
  sub->add_option("file", st->run.file, "Scenario file (YAML, docs/scenarios.md); required")->type_name("FILE");
  CLI::Option* seeds = sub->add_option("--seeds", st->seeds, "Number of seeds N: runs the seeds S .. S+N-1 (required)")
                             ->type_name("N");
  CLI::Option* out = sub->add_option("--out", st->run.out_dir, "Output directory (created if missing; required)")->type_name("DIR");
  CLI::Option* first = sub->add_option("--first-seed", st->first_seed, "First seed S (default: the scenario's seed)")->type_name("S");
  CLI::Option* threads =
      sub->add_option("--threads", st->threads, "Worker threads (default: one per CPU available to the process)")->type_name("T");
  CLI::Option* shard =
      sub->add_option("--shard", st->shard, "i/n: run only the seeds whose index (seed - S) % n == i, 0 <= i < n")->type_name("i/n");
  CLI::Option* set = sub->add_option("--set", st->run.overrides,
                                     "Override a field: path=value (YAML value), e.g. controller.k=2; repeatable")
                         ->allow_extra_args(false)
                         ->type_name("PATH=VALUE");
  CLI::Option* quiet = sub->add_flag("--quiet", st->run.quiet, "No progress on stderr and no summary line on stdout");
  sub->footer("Subcommand: 'tvcbf batch merge DIR... [--out DIR]' merges batch directories (see --help there).");

  auto* merge = sub->add_subcommand("merge", "Merge batch directories (e.g. the shards of one batch) into one");
  merge->add_option("dirs", st->merge.dirs, "Batch directories (each with batch.json, runs.jsonl, scenario.yaml)")
      ->required()
      ->type_name("DIR");
  merge->add_option("--out", st->merge.out_dir,
                    "Output directory for the merged batch (default: print the merged batch.json to stdout)")
      ->type_name("DIR");
  merge->add_flag("--quiet", st->merge.quiet, "Do not print the summary line");
  merge->footer("");

  return Command{sub, [st, merge, seeds, out, first, threads, shard, set, quiet] {
                   const std::string prefix = "tvcbf batch: ";
                   if (merge->parsed()) {
                     for (const CLI::Option* opt : {seeds, out, first, threads, shard, set, quiet}) {
                       if (opt->count() > 0) {
                         std::cerr << "tvcbf batch merge: " << opt->get_name()
                                   << " is an option of 'tvcbf batch', not of 'tvcbf batch merge'\n";
                         return kExitUsage;
                       }
                     }
                     if (!st->run.file.empty()) {
                       std::cerr << "tvcbf batch merge: unexpected FILE '" << st->run.file
                                 << "' before 'merge' (usage: tvcbf batch merge DIR... [--out DIR])\n";
                       return kExitUsage;
                     }
                     return RunBatchMergeCommand(st->merge);
                   }
                   BatchOptions o = st->run;
                   auto fail = [&](const std::string& message) {
                     std::cerr << prefix << message << "\nRun 'tvcbf batch --help' for more information.\n";
                     return kExitUsage;
                   };
                   if (o.file.empty()) return fail("FILE is required (the scenario file)");
                   if (seeds->count() == 0) return fail("--seeds is required");
                   if (out->count() == 0) return fail("--out is required");
                   const auto n = ParseU64(st->seeds);
                   if (!n || *n == 0) return fail("--seeds must be an integer >= 1, got " + st->seeds);
                   o.seeds = *n;
                   if (first->count() > 0) {
                     const auto s = ParseU64(st->first_seed);
                     if (!s) return fail("--first-seed must be an integer in [0, 2^64 - 1], got " + st->first_seed);
                     o.first_seed = *s;
                   }
                   if (threads->count() > 0) {
                     const auto t = ParseU64(st->threads);
                     if (!t || *t == 0 || *t > kMaxThreads) {
                       return fail("--threads must be an integer in [1, " + std::to_string(kMaxThreads) + "], got " +
                                   st->threads);
                     }
                     o.threads = static_cast<unsigned>(*t);
                   }
                   if (shard->count() > 0 && !ParseShard(st->shard, &o.shard_index, &o.shard_count)) {
                     return fail("--shard must be i/n with integers 0 <= i < n (e.g. 0/4), got " + st->shard);
                   }
                   return RunBatchCommand(o);
                 }};
}

}  // namespace tvcbf::tool
