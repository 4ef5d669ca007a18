// ArmController::Step (estimator updates, kinematics, barriers, QP) allocates
// nothing after construction.
#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/arm_sim.h"

namespace tvcbf::sim {
namespace {

TEST(ArmControllerAlloc, StepAllocatesNothing) {
  const Scenario s = io::LoadScenario(std::string(TVCBF_SOURCE_DIR) + "/scenarios/fr3_two_boxes.yaml", {});
  RunOptions o;
  o.record_inputs = true;
  const RunResult run = RunScenario(s, o);
  ArmController c(s);
  c.Step(run.arm_inputs[0]);  // warm-up: first-use paths
  g_allocations = 0;
  g_counting = true;
  int relaxed = 0;
  for (size_t i = 1; i < run.arm_inputs.size(); ++i) relaxed += c.Step(run.arm_inputs[i]).status == FilterStatus::kRelaxed;
  g_counting = false;
  EXPECT_EQ(g_allocations, 0) << "over " << run.arm_inputs.size() - 1 << " ticks";
  EXPECT_GT(relaxed, 0);  // the relaxed path was exercised too
}

// The pose danger modes: the full EKF prediction (orientation covariance)
// and psi_D on the 6-D ellipsoid allocate nothing either.
TEST(ArmControllerAlloc, PoseDangerStepAllocatesNothing) {
  for (const char* danger : {"controller.danger=pose", "controller.danger=pose_exact"}) {
    SCOPED_TRACE(danger);
    const Scenario s = io::LoadScenario(std::string(TVCBF_SOURCE_DIR) + "/scenarios/fr3_board_top_rotnoise.yaml",
                                        {danger, "duration=2.0"});
    RunOptions o;
    o.record_inputs = true;
    const RunResult run = RunScenario(s, o);
    ArmController c(s);
    c.Step(run.arm_inputs[0]);
    g_allocations = 0;
    g_counting = true;
    int rotated = 0;
    for (size_t i = 1; i < run.arm_inputs.size(); ++i) {
      const FilterOutput& out = c.Step(run.arm_inputs[i]);
      for (const PairBarrier& pb : out.pairs) rotated += pb.status == PairStatus::kOk && pb.dtheta_D.norm() > 0;
    }
    g_counting = false;
    EXPECT_EQ(g_allocations, 0) << "over " << run.arm_inputs.size() - 1 << " ticks";
    EXPECT_GT(rotated, 0);  // the orientation covariance reached psi_D
  }
}

}  // namespace
}  // namespace tvcbf::sim
