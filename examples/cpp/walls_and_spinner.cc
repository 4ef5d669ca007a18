// walls_and_spinner: a scenario file with two static walls (motion type
// static) and a spinning capsule (scenarios/walls_spinning_planar.yaml), run
// through the simulation harness as `tvcbf run` does (without writing files):
// the outcome, and per obstacle (by its name) the smallest FCL distance to
// the robot over the run, from the log's dist_r<i>_o<j>_p<l> columns.
// Usage: example_walls_and_spinner [SCENARIO]   (default: the source tree's file)
// The Python twin is examples/python/walls_and_spinner.py (same output).

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/motion.h"
#include "tvcbf/sim/run.h"

#ifndef TVCBF_SOURCE_DIR
#define TVCBF_SOURCE_DIR "."
#endif

int main(int argc, char** argv) {
  using namespace tvcbf;
  const std::string file = argc > 1 ? argv[1] : TVCBF_SOURCE_DIR "/scenarios/walls_spinning_planar.yaml";
  const sim::Scenario s = io::LoadScenario(file, {});
  const sim::RunResult r = sim::RunScenario(s);
  const sim::RunSummary& m = r.summary;
  std::printf("%s: %s, min distance %.4f m, min h_true %.4f, goal %s at %.2f s, %d ticks\n", s.name.c_str(),
              m.collided ? "COLLIDED" : "safe", m.min_distance, m.min_h_true, m.goal_reached ? "reached" : "not reached",
              m.time_to_goal, m.ticks);
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    double d = std::numeric_limits<double>::infinity();
    const std::string tag = "_o" + std::to_string(j) + "_";
    for (size_t c = 0; c < r.log.columns.size(); ++c) {
      const std::string& name = r.log.columns[c];
      if (name.rfind("dist_r", 0) != 0 || name.find(tag) == std::string::npos) continue;
      for (int row = 0; row < r.log.rows(); ++row) d = std::min(d, r.log.at(row, static_cast<int>(c)));
    }
    std::printf("  %-10s (%s) closest %.4f m\n", s.obstacles[j].name.c_str(),
                sim::IsStatic(s.obstacles[j].motion) ? "static" : "moving", d);
  }
  return m.collided ? 1 : 0;
}
