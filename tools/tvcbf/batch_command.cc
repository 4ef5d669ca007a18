#include "tvcbf/batch_command.h"

#include <charconv>
#include <iostream>
#include <memory>
#include <string_view>
#include <system_error>

#include <CLI/CLI.hpp>

#include "tvcbf/batch_merge.h"
#include "tvcbf/batch_runner.h"

namespace tvcbf::tool {
bool ParseShard(const std::string& text, std::uint64_t* index, std::uint64_t* count) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  const auto i = ParseUnsigned(std::string_view(text).substr(0, slash));
  const auto n = ParseUnsigned(std::string_view(text).substr(slash + 1));
  if (!i || !n || *n == 0 || *i >= *n) return false;
  *index = *i;
  *count = *n;
  return true;
}

std::string ParseSeedsAndThreads(const std::string& seeds, const std::string* first_seed, const std::string* threads,
                                 std::uint64_t* num_seeds, std::optional<std::uint64_t>* first, unsigned* num_threads) {
  const auto n = ParseUnsigned(seeds);
  if (!n || *n == 0) return "--seeds must be an integer >= 1, got " + seeds;
  *num_seeds = *n;
  if (first_seed) {
    const auto s = ParseUnsigned(*first_seed);
    if (!s) return "--first-seed must be an integer in [0, 2^64 - 1], got " + *first_seed;
    *first = *s;
  }
  if (threads) {
    const auto t = ParseUnsigned(*threads);
    if (!t || *t == 0 || *t > kMaxThreads) {
      return "--threads must be an integer in [1, " + std::to_string(kMaxThreads) + "], got " + *threads;
    }
    *num_threads = static_cast<unsigned>(*t);
  }
  return "";
}

int RunBatchCommand(const BatchOptions& options) {
  try {
    return RunBatch(options);
  } catch (const BatchUsageError& e) {
    std::cerr << e.what() << "\n";
    return kExitUsage;
  }
}

int RunBatchMergeCommand(const BatchMergeOptions& options) {
  try {
    return RunMerge(options);
  } catch (const BatchUsageError& e) {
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
                   const std::string counts =
                       ParseSeedsAndThreads(st->seeds, first->count() > 0 ? &st->first_seed : nullptr,
                                            threads->count() > 0 ? &st->threads : nullptr, &o.seeds, &o.first_seed, &o.threads);
                   if (!counts.empty()) return fail(counts);
                   if (shard->count() > 0 && !ParseShard(st->shard, &o.shard_index, &o.shard_count)) {
                     return fail("--shard must be i/n with integers 0 <= i < n (e.g. 0/4), got " + st->shard);
                   }
                   return RunBatchCommand(o);
                 }};
}

}  // namespace tvcbf::tool
