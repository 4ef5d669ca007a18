#include "tvcbf/batch_runner.h"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tvcbf/io/atomic_file.h"
#include "tvcbf/batch_files.h"
#include "tvcbf/batch_progress.h"
#include "tvcbf/io/run_output.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/run.h"

namespace tvcbf::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct Job {
  std::uint64_t seed;
  std::string line;
};

}  // namespace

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

int RunBatch(const BatchOptions& o) {
  const std::string prefix = "tvcbf batch: ";
  if (o.seeds == 0) throw BatchUsageError(prefix + "--seeds must be an integer >= 1, got 0");
  if (o.shard_count == 0 || o.shard_index >= o.shard_count) {
    throw BatchUsageError(prefix + "--shard must be i/n with integers 0 <= i < n, got " +
                          std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count));
  }
  if (o.threads > kMaxThreads) {
    throw BatchUsageError(prefix + "--threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                          std::to_string(o.threads));
  }

  sim::Scenario scenario;
  nlohmann::json resolved;
  try {
    scenario = io::LoadScenario(o.file, o.overrides, &resolved);
  } catch (const io::ScenarioError& e) {
    throw BatchUsageError(prefix + e.what());
  }
  const std::uint64_t s0 = o.first_seed ? *o.first_seed : scenario.seed;
  if (o.seeds - 1 > std::numeric_limits<std::uint64_t>::max() - s0) {
    throw BatchUsageError(prefix + "--seeds " + std::to_string(o.seeds) + " from seed " + std::to_string(s0) +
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
    io::WriteFileAtomic(dir / "scenario.yaml", io::ToYaml(resolved) + "\n");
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
  BatchProgress progress(jobs, !o.quiet);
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
        std::string line = Compact(io::SummaryToJson(r.summary, scenario.description));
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
    io::WriteFileAtomic(dir / "runs.jsonl", RunsJsonl(runs));
    io::WriteFileAtomic(dir / "batch.json", Pretty(batch) + "\n");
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

}  // namespace tvcbf::tool
