// tvcbf sweep with a runner that fails some runs: a failed run is recorded
// with its error and counted (exit code, sweep.json, sweep.csv); --resume runs
// exactly the failed runs again and gives the sweep a clean run gives.

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tvcbf/batch_command.h"
#include "tvcbf/sweep_command.h"

namespace tvcbf::tool {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// runs.jsonl without the measured step times (they differ between two runs of a seed).
std::vector<nlohmann::json> Untimed(const fs::path& dir) {
  std::vector<nlohmann::json> out;
  std::istringstream in(Read(dir / "runs.jsonl"));
  std::string line;
  while (std::getline(in, line)) {
    nlohmann::json j = nlohmann::json::parse(line);
    j.erase("step_time_us");
    out.push_back(j);
  }
  return out;
}

class SweepFailures : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("tvcbf_sweep_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    o_.file = std::string(TVCBF_SOURCE_DIR) + "/scenarios/circles_noise_aware.yaml";
    o_.grid = {ParseGrid("controller.k=0,1")};
    o_.seeds = 3;
    o_.first_seed = 10;
    o_.threads = 2;
    o_.overrides = {"duration=2.0"};
    o_.quiet = true;
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  SweepOptions o_;
};

TEST_F(SweepFailures, RecordedCountedAndRunAgainOnResume) {
  SweepOptions clean = o_;
  clean.out_dir = (root_ / "clean").string();
  ASSERT_EQ(RunSweep(clean), kExitOk);

  // Point 1, seed 11 fails.
  o_.out_dir = (root_ / "failing").string();
  std::atomic<int> calls{0};
  const auto failing = [&](const sim::Scenario& s) {
    ++calls;
    if (s.controller.params.k == 1.0 && s.seed == 11) throw std::runtime_error("injected failure");
    return sim::RunScenario(s);
  };
  EXPECT_EQ(RunSweep(o_, failing), kExitFailure);
  EXPECT_EQ(calls.load(), 6);
  const nlohmann::json sweep = nlohmann::json::parse(Read(root_ / "failing" / "sweep.json"));
  EXPECT_EQ(sweep["runs"], 6);
  EXPECT_EQ(sweep["failed"], 1);
  const auto runs = Untimed(root_ / "failing");
  ASSERT_EQ(runs.size(), 6u);
  EXPECT_EQ(runs[4]["point"], 1);
  EXPECT_EQ(runs[4]["seed"], 11);
  EXPECT_EQ(runs[4]["error"], "injected failure");
  // sweep.csv: point 1 has 2 runs and 1 failed.
  std::istringstream csv(Read(root_ / "failing" / "sweep.csv"));
  std::string header, row0, row1;
  std::getline(csv, header);
  std::getline(csv, row0);
  std::getline(csv, row1);
  EXPECT_EQ(header.rfind("controller.k,runs,failed,", 0), 0u) << header;
  EXPECT_EQ(row0.rfind("0,3,0,", 0), 0u) << row0;
  EXPECT_EQ(row1.rfind("1,2,1,", 0), 0u) << row1;

  // --resume runs the failed run (and only it) again.
  calls = 0;
  const auto counting = [&](const sim::Scenario& s) {
    ++calls;
    return sim::RunScenario(s);
  };
  o_.resume = true;
  EXPECT_EQ(RunSweep(o_, counting), kExitOk);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(Untimed(root_ / "failing"), Untimed(root_ / "clean"));
  EXPECT_EQ(Read(root_ / "failing" / "sweep.json"), Read(root_ / "clean" / "sweep.json"));
}

TEST_F(SweepFailures, EditedScenarioIsADifferentSweep) {
  const fs::path copy = root_ / "scenario.yaml";
  fs::copy_file(o_.file, copy);
  o_.file = copy.string();
  o_.out_dir = (root_ / "out").string();
  ASSERT_EQ(RunSweep(o_), kExitOk);
  {
    std::ofstream append(copy, std::ios::app);
    append << "\n# edited\n";
  }
  o_.resume = true;
  try {
    RunSweep(o_);
    FAIL() << "an edited scenario file was resumed";
  } catch (const BatchUsageError& e) {
    EXPECT_NE(std::string(e.what()).find("the scenario file's content differs"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tvcbf::tool
