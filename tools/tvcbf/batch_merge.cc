#include "tvcbf/batch_merge.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tvcbf/io/atomic_file.h"
#include "tvcbf/batch_files.h"
#include "tvcbf/batch_statistics.h"
#include "tvcbf/io/yaml.h"

namespace tvcbf::tool {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct Part {
  std::string dir;
  ordered_json batch;
  nlohmann::json tree;  // scenario.yaml without its seed
  BatchMeta meta;
  std::vector<ordered_json> runs;
};

const ordered_json& Field(const ordered_json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw BatchUsageError(where + ": missing field \"" + key + "\"");
  return *it;
}

std::uint64_t U64Field(const ordered_json& j, const char* key, const std::string& where) {
  const ordered_json& v = Field(j, key, where);
  if (!v.is_number_unsigned()) {
    throw BatchUsageError(where + ": " + key + " must be a non-negative integer, got " + Describe(v));
  }
  return v.get<std::uint64_t>();
}

std::string StringField(const ordered_json& j, const char* key, const std::string& where) {
  const ordered_json& v = Field(j, key, where);
  if (!v.is_string()) throw BatchUsageError(where + ": " + key + " must be a string, got " + Describe(v));
  return v.get<std::string>();
}

Part ReadPart(const std::string& dir) {
  Part p;
  p.dir = dir;
  if (!fs::is_directory(dir)) throw BatchUsageError(dir + ": not a directory");
  const fs::path d(dir);
  const std::string batch_file = (d / "batch.json").string();
  {
    std::ifstream in(batch_file);
    if (!in) throw BatchUsageError(batch_file + ": cannot open (not a batch directory, or the batch did not finish)");
    p.batch = ordered_json::parse(in, nullptr, false);
    if (p.batch.is_discarded() || !p.batch.is_object()) throw BatchUsageError(batch_file + ": not a JSON object");
  }
  BatchMeta& m = p.meta;
  m.scenario = StringField(p.batch, "scenario", batch_file);
  m.description = StringField(p.batch, "description", batch_file);
  m.controller = StringField(p.batch, "controller", batch_file);
  m.file = StringField(p.batch, "file", batch_file);
  m.overrides = Field(p.batch, "overrides", batch_file);
  if (!m.overrides.is_array()) throw BatchUsageError(batch_file + ": overrides must be an array");
  const ordered_json& seeds = Field(p.batch, "seeds", batch_file);
  if (!seeds.is_object()) throw BatchUsageError(batch_file + ": seeds must be an object");
  m.seeds.first = U64Field(seeds, "first", batch_file + ": seeds");
  m.seeds.count = U64Field(seeds, "count", batch_file + ": seeds");
  if (m.seeds.count == 0 || m.seeds.count - 1 > std::numeric_limits<std::uint64_t>::max() - m.seeds.first) {
    throw BatchUsageError(batch_file + ": seeds.count out of range, got " + std::to_string(m.seeds.count));
  }
  const ordered_json& shard = Field(p.batch, "shard", batch_file);
  if (shard.is_null()) {
    m.seeds.has_shard = false;
  } else if (shard.is_object()) {
    m.seeds.shard_index = U64Field(shard, "index", batch_file + ": shard");
    m.seeds.shard_count = U64Field(shard, "count", batch_file + ": shard");
    if (m.seeds.shard_index >= m.seeds.shard_count) {
      throw BatchUsageError(batch_file + ": shard index must be < count");
    }
  } else {
    throw BatchUsageError(batch_file + ": shard must be an object or null");
  }
  const std::uint64_t declared_runs = U64Field(p.batch, "runs", batch_file);

  const std::string yaml_file = (d / "scenario.yaml").string();
  try {
    p.tree = io::LoadYamlFile(yaml_file);
  } catch (const io::ScenarioError& e) {
    throw BatchUsageError(e.what());
  }
  if (p.tree.is_object()) p.tree.erase("seed");

  const std::string runs_file = (d / "runs.jsonl").string();
  std::ifstream in(runs_file);
  if (!in) throw BatchUsageError(runs_file + ": cannot open");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = runs_file + ":" + std::to_string(n);
    ordered_json r = ordered_json::parse(line, nullptr, false);
    if (r.is_discarded()) throw BatchUsageError(where + ": not valid JSON");
    if (const std::string problem = CheckRunRecord(r); !problem.empty()) {
      throw BatchUsageError(where + ": " + problem);
    }
    if (StringField(r, "scenario", where) != m.scenario || StringField(r, "controller", where) != m.controller) {
      throw BatchUsageError(where + ": a run of " + r["scenario"].get<std::string>() + " (" +
                            r["controller"].get<std::string>() + "), but batch.json is of " + m.scenario + " (" +
                            m.controller + ")");
    }
    const std::uint64_t seed = r["seed"].get<std::uint64_t>();
    if (!m.seeds.Contains(seed)) {
      throw BatchUsageError(where + ": seed " + std::to_string(seed) + " is not one of the batch's seeds (" +
                            m.seeds.Describe() + ")");
    }
    p.runs.push_back(std::move(r));
  }
  if (in.bad()) throw BatchUsageError(runs_file + ": cannot read");
  if (p.runs.size() != declared_runs) {
    throw BatchUsageError(runs_file + " has " + std::to_string(p.runs.size()) + " runs, but " + batch_file +
                          " says " + std::to_string(declared_runs));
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

}  // namespace

int RunMerge(const BatchMergeOptions& o) {
  const std::string prefix = "tvcbf batch merge: ";
  if (o.dirs.empty()) throw BatchUsageError(prefix + "no batch directories given");
  std::vector<Part> parts;
  for (const std::string& d : o.dirs) {
    try {
      parts.push_back(ReadPart(d));
    } catch (const BatchUsageError& e) {
      throw BatchUsageError(prefix + e.what());
    } catch (const nlohmann::json::exception& e) {
      throw BatchUsageError(prefix + d + ": " + e.what());
    }
  }
  const Part& p0 = parts.front();
  for (const Part& p : parts) {
    const std::string pair = p0.dir + " and " + p.dir;
    if (p.meta.scenario != p0.meta.scenario || p.meta.controller != p0.meta.controller) {
      throw BatchUsageError(prefix + pair + " are batches of different scenarios (" + p0.meta.scenario + " with " +
                            p0.meta.controller + " vs " + p.meta.scenario + " with " + p.meta.controller + ")");
    }
    if (p.meta.overrides != p0.meta.overrides) {
      throw BatchUsageError(prefix + pair + " have different overrides (" + Describe(p0.meta.overrides) + " vs " +
                            Describe(p.meta.overrides) + ")");
    }
    if (p.tree != p0.tree) {
      const nlohmann::json patch = nlohmann::json::diff(p0.tree, p.tree);
      const std::string path = patch.empty() ? "" : patch[0].value("path", "");
      throw BatchUsageError(prefix + pair + " were run from different scenario files (scenario.yaml differs at " +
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
        throw BatchUsageError(prefix + "seed " + std::to_string(seed) + " has different results in " +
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
    io::WriteFileAtomic(dir / "scenario.yaml", io::ToYaml(tree) + "\n");
    io::WriteFileAtomic(dir / "runs.jsonl", RunsJsonl(runs));
    io::WriteFileAtomic(dir / "batch.json", Pretty(batch) + "\n");
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  }
  if (!o.quiet) std::printf("%s; merged from %zu directories\n", SummaryLine(batch).c_str(), parts.size());
  return kExitOk;
}

}  // namespace tvcbf::tool
