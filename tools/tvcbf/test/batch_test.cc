// `tvcbf batch` pieces: the Wilson interval and quantiles its statistics use
// (the library's, tvcbf/common/statistics.h), --shard parsing, the
// runs.jsonl record check and the batch statistics (null handling, order).
// The command itself is exercised end to end by batch_cli_test.py.
#include <algorithm>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tvcbf/batch_command.h"
#include "tvcbf/batch_statistics.h"
#include "tvcbf/common/statistics.h"
#include "tvcbf/io/run_output.h"
#include "tvcbf/sim/run.h"

namespace tvcbf::tool {
namespace {

using nlohmann::ordered_json;
using io::SummaryToJson;
using tvcbf::Interval;
using tvcbf::Quantile;
using tvcbf::QuantileOfSorted;
using tvcbf::WilsonInterval;

constexpr double kZ2 = 1.96 * 1.96;

TEST(WilsonInterval, Extremes) {
  const Interval none = WilsonInterval(0, 20);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, kZ2 / (20 + kZ2), 1e-15);  // p = 0: [0, z^2 / (n + z^2)]
  const Interval all = WilsonInterval(20, 20);
  EXPECT_EQ(all.hi, 1.0);
  EXPECT_NEAR(all.lo, 20 / (20 + kZ2), 1e-15);
  const Interval one = WilsonInterval(1, 1);
  EXPECT_EQ(one.hi, 1.0);
  EXPECT_NEAR(one.lo, 1 / (1 + kZ2), 1e-15);
}

TEST(WilsonInterval, MiddleValuesAndSymmetry) {
  // Reference values from the formula evaluated independently (Python).
  const Interval a = WilsonInterval(5, 20);
  EXPECT_NEAR(a.lo, 0.11186005278940311, 1e-15);
  EXPECT_NEAR(a.hi, 0.4687050099580635, 1e-15);
  const Interval b = WilsonInterval(1, 1000);
  EXPECT_NEAR(b.lo, 0.0001765418290572713, 1e-16);
  EXPECT_NEAR(b.hi, 0.0056427029601604705, 1e-15);
  for (std::uint64_t n : {1u, 2u, 7u, 100u, 12345u}) {
    for (std::uint64_t k = 0; k <= n; k += 1 + n / 13) {
      const Interval x = WilsonInterval(k, n), y = WilsonInterval(n - k, n);
      EXPECT_NEAR(x.lo, 1 - y.hi, 1e-12) << k << "/" << n;
      const double p = static_cast<double>(k) / static_cast<double>(n);
      EXPECT_LE(x.lo, p);
      EXPECT_GE(x.hi, p);
      EXPECT_GE(x.lo, 0.0);
      EXPECT_LE(x.hi, 1.0);
    }
  }
  EXPECT_TRUE(std::isnan(WilsonInterval(0, 0).lo));
}

TEST(Quantile, LinearInterpolation) {
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_EQ(Quantile(v, 0.0), 1);
  EXPECT_EQ(Quantile(v, 1.0), 4);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.99), 3.97);
  EXPECT_EQ(Quantile({7.5}, 0.3), 7.5);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(Quantile, OrderedEvenWithRounding) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> v(1 + trial % 37);
    for (double& x : v) x = trial % 3 == 0 ? std::round(u(rng)) * 1e-300 : u(rng);
    std::sort(v.begin(), v.end());
    double last = -std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 1000; ++i) {
      const double q = QuantileOfSorted(v, i / 1000.0);  // what BatchStatistics uses
      ASSERT_GE(q, last);
      ASSERT_GE(q, v.front());
      ASSERT_LE(q, v.back());
      last = q;
    }
  }
}

TEST(ParseShard, Forms) {
  std::uint64_t i = 99, n = 99;
  ASSERT_TRUE(ParseShard("0/1", &i, &n));
  EXPECT_EQ(i, 0u);
  EXPECT_EQ(n, 1u);
  ASSERT_TRUE(ParseShard("2/3", &i, &n));
  EXPECT_EQ(i, 2u);
  EXPECT_EQ(n, 3u);
  for (const char* bad : {"3/2", "3/3", "0/0", "1", "", "/", "1/", "/2", "-1/2", "+1/2", "1/2/3", " 1/2", "1/ 2",
                          "1/2 ", "a/b", "0x1/2", "1/18446744073709551616"}) {
    i = n = 99;
    EXPECT_FALSE(ParseShard(bad, &i, &n)) << bad;
    EXPECT_EQ(i, 99u) << bad;
  }
}

sim::RunSummary Summary(std::uint64_t seed, bool collided, double min_distance, int relaxed = 0) {
  sim::RunSummary s;
  s.scenario = "t";
  s.controller = "tvcbf";
  s.seed = seed;
  s.ticks = 100;
  s.collided = collided;
  s.min_distance = min_distance;
  s.min_h_true = min_distance / 2;
  s.step_time_us = {1.0 + static_cast<double>(seed), 2.0 + static_cast<double>(seed), 3.0};
  s.status_counts["ok"] = 100 - relaxed;
  if (relaxed > 0) s.status_counts["relaxed"] = relaxed;
  return s;
}

TEST(CheckRunRecord, AcceptsSummariesNamesProblems) {
  const ordered_json good = SummaryToJson(Summary(4, false, 0.5), "d");
  EXPECT_EQ(CheckRunRecord(good), "");
  ordered_json r = good;
  r.erase("min_distance");
  EXPECT_EQ(CheckRunRecord(r), "missing field \"min_distance\"");
  r = good;
  r["min_distance"] = "x";
  EXPECT_EQ(CheckRunRecord(r), "min_distance must be a number or null, got \"x\"");
  r = good;
  r["seed"] = -1;
  EXPECT_EQ(CheckRunRecord(r), "seed must be a non-negative integer, got -1");
  r = good;
  r["collided"] = 1;
  EXPECT_EQ(CheckRunRecord(r), "collided must be true or false, got 1");
  r = good;
  r["ticks"] = 0;
  EXPECT_EQ(CheckRunRecord(r), "ticks must be an integer >= 1, got 0");
  r = good;
  r["step_time_us"].erase("p99");
  EXPECT_EQ(CheckRunRecord(r), "missing field \"step_time_us.p99\"");
  r = good;
  r["status_counts"]["ok"] = 1.5;
  EXPECT_EQ(CheckRunRecord(r), "status_counts must be an object of non-negative integers, got {\"ok\":1.5}");
  EXPECT_EQ(CheckRunRecord(ordered_json::array()), "a run must be a JSON object, got []");
}

TEST(BatchStatistics, CountsRatesQuantilesAndNulls) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<ordered_json> runs;
  runs.push_back(SummaryToJson(Summary(1, true, -0.2, 10), "d"));
  runs.push_back(SummaryToJson(Summary(2, false, std::nan(""), 0), "d"));  // non-finite: null, left out
  runs.push_back(SummaryToJson(Summary(3, false, inf, 30), "d"));
  runs.push_back(SummaryToJson(Summary(4, true, 0.4), "d"));
  runs.push_back(SummaryToJson(Summary(5, false, 0.1), "d"));
  for (const auto& r : runs) ASSERT_EQ(CheckRunRecord(r), "");
  EXPECT_TRUE(runs[1]["min_distance"].is_null());
  const ordered_json s = BatchStatistics(runs);
  EXPECT_EQ(s["runs"], 5);
  EXPECT_EQ(s["collisions"], 2);
  EXPECT_DOUBLE_EQ(s["collision_rate"].get<double>(), 0.4);
  const Interval ci = WilsonInterval(2, 5);
  EXPECT_EQ(s["collision_rate_ci95"], ordered_json::array({ci.lo, ci.hi}));
  EXPECT_EQ(s["collided_seeds"], ordered_json::array({1, 4}));
  EXPECT_DOUBLE_EQ(s["relaxed_tick_fraction_mean"].get<double>(), (0.1 + 0.3) / 5);
  EXPECT_EQ(s["fallback_tick_fraction_mean"], 0.0);
  EXPECT_EQ(s["goal_reached_rate"], 0.0);
  const ordered_json& md = s["quantiles"]["min_distance"];  // over -0.2, 0.1, 0.4
  EXPECT_EQ(md["min"], -0.2);
  EXPECT_DOUBLE_EQ(md["median"].get<double>(), 0.1);
  EXPECT_EQ(md["max"], 0.4);
  const ordered_json& sm = s["quantiles"]["step_time_us_median"];  // 2 .. 6
  EXPECT_EQ(sm["min"], 2.0);
  EXPECT_DOUBLE_EQ(sm["p25"].get<double>(), 3.0);
  EXPECT_EQ(sm["max"], 6.0);
  const std::string text = s.dump();
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
}

TEST(BatchStatistics, NoRuns) {
  const ordered_json s = BatchStatistics({});
  EXPECT_EQ(s["runs"], 0);
  EXPECT_TRUE(s["collision_rate"].is_null());
  EXPECT_TRUE(s["collision_rate_ci95"].is_null());
  EXPECT_TRUE(s["goal_reached_rate"].is_null());
  EXPECT_TRUE(s["quantiles"]["min_distance"]["median"].is_null());
  EXPECT_EQ(s["collided_seeds"], ordered_json::array());
}

}  // namespace
}  // namespace tvcbf::tool
