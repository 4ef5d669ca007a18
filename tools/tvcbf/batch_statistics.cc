#include "tvcbf/batch_statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "tvcbf/batch_files.h"
#include "tvcbf/common/statistics.h"

namespace tvcbf::tool {

using nlohmann::ordered_json;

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
    for (const auto& [name, level] : kLevels) {
      q[name] = v.empty() ? ordered_json(nullptr) : Num(tvcbf::QuantileOfSorted(v, level));
    }
    return q;
  };
  const double nn = static_cast<double>(n);
  // A sum over the runs divided by their number; null without runs.
  auto per_run = [&](double sum) { return n > 0 ? Num(sum / nn) : ordered_json(nullptr); };
  // The 95 % Wilson interval of k of the runs; null without runs.
  auto ci95 = [&](std::uint64_t k) {
    if (n == 0) return ordered_json(nullptr);
    const tvcbf::Interval ci = tvcbf::WilsonInterval(k, n);
    return ordered_json::array({Num(ci.lo), Num(ci.hi)});
  };
  ordered_json s;
  s["runs"] = n;
  s["collisions"] = collisions;
  s["collision_rate"] = per_run(static_cast<double>(collisions));
  s["collision_rate_ci95"] = ci95(collisions);
  s["goal_reached_rate"] = per_run(static_cast<double>(goals));
  s["relaxed_tick_fraction_mean"] = per_run(relaxed_sum);
  s["fallback_tick_fraction_mean"] = per_run(fallback_sum);
  s["unsafe_runs"] = unsafe;
  s["unsafe_rate"] = per_run(static_cast<double>(unsafe));
  s["unsafe_rate_ci95"] = ci95(unsafe);
  s["unsafe_tick_fraction_mean"] = per_run(unsafe_tick_sum);
  s["mahalanobis_coverage_mean"] =
      coverage_runs > 0 ? Num(coverage_sum / static_cast<double>(coverage_runs)) : ordered_json(nullptr);
  s["quantiles"] = {{"min_distance", quantiles(min_distance)},
                    {"min_h_true", quantiles(min_h_true)},
                    {"step_time_us_median", quantiles(step_median)},
                    {"step_time_us_p99", quantiles(step_p99)}};
  s["collided_seeds"] = collided;
  return s;
}

}  // namespace tvcbf::tool
