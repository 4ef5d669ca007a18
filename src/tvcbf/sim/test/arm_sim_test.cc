// The arm harness: plants, joint-limit bounds, the generated MuJoCo model,
// and the FR3 scenarios' claims (the still arm is struck; the filter keeps
// it clear) on both plants.
#include "tvcbf/sim/arm_sim.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/io/scenario_file.h"

namespace tvcbf::sim {
namespace {

std::string ScenarioFile(const std::string& name) { return std::string(TVCBF_SOURCE_DIR) + "/scenarios/" + name + ".yaml"; }

Scenario Load(const std::string& name, const std::vector<std::string>& sets = {}) {
  return io::LoadScenario(ScenarioFile(name), sets);
}

TEST(ArmPlant, KinematicLagAndAccelerationLimit) {
  Scenario s = Load("fr3_two_boxes");
  auto plant = MakeKinematicArmPlant(s);
  const int n = 7;
  // A small step (0.05 rad/s): first-order lag, qdot = u (1 - exp(-t / tau)) (the limit 10 rad/s^2 is not reached).
  Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 0.05);
  const double h = 1e-3;
  for (int k = 0; k < 30; ++k) plant->Step(h, u);
  const double expected = 0.05 * (1 - std::pow(1 - h / s.arm.lag, 30));  // the discrete lag, exactly
  EXPECT_NEAR(plant->qdot()[0], expected, 1e-12);
  EXPECT_NEAR(plant->qdot()[0], 0.05 * (1 - std::exp(-0.03 / s.arm.lag)), 5e-4);  // Euler at h / tau = 1/30
  // A large step: the acceleration limit caps the rise at 10 rad/s^2.
  auto p2 = MakeKinematicArmPlant(s);
  u.setConstant(1.0);
  for (int k = 0; k < 20; ++k) p2->Step(h, u);
  EXPECT_NEAR(p2->qdot()[0], 20 * h * 10.0, 1e-12);
}

TEST(ArmController, JointLimitsBecomeVelocityBounds) {
  const Scenario s = Load("fr3_two_boxes", {"duration=0.1"});
  ArmTickInput in;
  in.q = s.arm.qbar;
  const Eigen::VectorXd q_max = s.arm.model->chain.PositionUpperLimits();
  in.q[3] = q_max[3] - 0.01;  // joint 4 close to its upper limit ...
  in.q[1] = s.arm.model->chain.PositionLowerLimits()[1] + 0.02;  // ... and joint 2 near its lower limit
  in.qdot = Eigen::VectorXd::Zero(7);
  in.truth.resize(s.obstacles.size());
  for (size_t j = 0; j < s.obstacles.size(); ++j) in.truth[j] = Evaluate(s.obstacles[j].motion, 0.0);
  Scenario t = s;
  t.estimator.type = EstimatorType::kTruth;
  t.arm.qbar[3] = q_max[3];  // now the PD pushes joint 4 into its limit
  ArmController ct(t);
  const FilterOutput& f = ct.Step(in);
  ASSERT_TRUE(f.status == FilterStatus::kOk || f.status == FilterStatus::kRelaxed);
  EXPECT_LE(f.u[3], t.arm.joint_limit_gain * 0.01 + 1e-12);
  EXPECT_GE(f.u[1], -t.arm.joint_limit_gain * 0.02 - 1e-12);
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(f.u[i]), t.arm.qdot_max[i] + 1e-12);
}

TEST(MujocoPlant, GeneratedModelMatchesTheKinematics) {
  if (!HaveMujoco()) GTEST_SKIP() << "built without MuJoCo (TVCBF_WITH_MUJOCO=OFF)";
  Scenario s = Load("fr3_board_top");
  RobotData d(*s.arm.model);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = s.arm.qbar + 0.3 * Eigen::VectorXd::Random(7);
    ForwardKinematics(*s.arm.model, d, q);
    const std::vector<Pose> mj = MujocoFramePoses(s, q);
    ASSERT_EQ(mj.size(), d.chain.X_WF.size());
    for (size_t f = 0; f < mj.size(); ++f) {
      EXPECT_LT((mj[f].translation() - d.chain.X_WF[f].translation()).norm(), 1e-9) << s.arm.model->chain.frame(static_cast<int>(f)).name;
      EXPECT_LT((mj[f].rotation() - d.chain.X_WF[f].rotation()).norm(), 1e-9);
    }
  }
}

TEST(MujocoPlant, ServoHoldsAgainstGravityAndTracksTheCommand) {
  if (!HaveMujoco()) GTEST_SKIP() << "built without MuJoCo (TVCBF_WITH_MUJOCO=OFF)";
  Scenario s = Load("fr3_board_top", {"plant=mujoco"});
  auto plant = MakeMujocoArmPlant(s);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 1000; ++k) plant->Step(1e-3, zero);
  EXPECT_LT((plant->q() - s.arm.q0).cwiseAbs().maxCoeff(), 2e-3) << "sags under gravity";
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(7, 0.2);
  for (int k = 0; k < 500; ++k) plant->Step(1e-3, u);
  EXPECT_LT((plant->qdot() - u).cwiseAbs().maxCoeff(), 0.02);
  // Position follows the integrated command (up to the servo's lag).
  EXPECT_LT(((plant->q() - s.arm.q0) - 0.5 * u).cwiseAbs().maxCoeff(), 0.02);
}

// The paper's FR3 claim, for each experiment: the obstacle path strikes the
// arm if it stays at qbar (controller none), and the TVCBF keeps it clear
// with h_true >= 0 on the kinematic plant (MuJoCo: ArmScenarioMujoco).
class ArmScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(ArmScenario, StillArmIsStruckFilteredArmIsNot) {
  const RunResult still = RunScenario(Load(GetParam(), {"controller.type=none"}));
  EXPECT_TRUE(still.summary.collided);
  const RunResult ours = RunScenario(Load(GetParam()));
  EXPECT_FALSE(ours.summary.collided) << "first collision at " << ours.summary.first_collision_time;
  EXPECT_GE(ours.summary.min_h_true, 0.0);
  EXPECT_GT(ours.summary.min_distance, 0.0);
  EXPECT_EQ(ours.summary.status_counts.count("fallback"), 0u);
}

INSTANTIATE_TEST_SUITE_P(Fr3, ArmScenario, ::testing::Values("fr3_board_top", "fr3_board_behind", "fr3_two_boxes"));

class ArmScenarioMujoco : public ::testing::TestWithParam<const char*> {};

TEST_P(ArmScenarioMujoco, FilteredArmIsNotStruck) {
  if (!HaveMujoco()) GTEST_SKIP() << "built without MuJoCo (TVCBF_WITH_MUJOCO=OFF)";
  const RunResult ours = RunScenario(Load(GetParam(), {"plant=mujoco"}));
  EXPECT_FALSE(ours.summary.collided) << "first collision at " << ours.summary.first_collision_time;
  EXPECT_GE(ours.summary.min_h_true, 0.0);
}

// Without MuJoCo, plant: mujoco is a clear error, not a crash.
TEST(MujocoPlant, UnavailableIsAClearError) {
  if (HaveMujoco()) GTEST_SKIP() << "built with MuJoCo";
  try {
    RunScenario(Load("fr3_board_top", {"plant=mujoco"}));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plant mujoco needs a tvcbf built with MuJoCo"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MakeMujocoArmPlant(Load("fr3_board_top")), std::runtime_error);
}

INSTANTIATE_TEST_SUITE_P(Fr3, ArmScenarioMujoco, ::testing::Values("fr3_board_top", "fr3_board_behind", "fr3_two_boxes"));

}  // namespace
}  // namespace tvcbf::sim

namespace tvcbf::sim {
namespace {

// The scenario design rule (docs/arm.md, "Obstacle paths"): where each board
// stops, some configuration within 0.5 rad of qbar per joint, on the arm's
// side of the board (below the top board, in front of the rear one), clears
// it with alpha* > 1.1 -- an escape exists.
TEST(ArmScenarioDesign, BoardsLeaveAnEscapeNearQbar) {
  struct Case {
    const char* name;
    double t_stop;
    int axis;     // the coordinate that must stay on the arm's side
    int side;     // -1: every primitive centre below the board (coordinate less); +1: in front (greater)
  };
  for (const Case& c : {Case{"fr3_board_top", 2.0, 2, -1}, Case{"fr3_board_behind", 2.0, 0, +1}}) {
    const Scenario s = io::LoadScenario(std::string(TVCBF_SOURCE_DIR) + "/scenarios/" + c.name + ".yaml", {});
    const MotionState board = Evaluate(s.obstacles[0].motion, c.t_stop);
    RobotData d(*s.arm.model);
    const Eigen::VectorXd lo = s.arm.model->chain.PositionLowerLimits(), hi = s.arm.model->chain.PositionUpperLimits();
    // At qbar the stopped board strikes the arm...
    ForwardKinematics(*s.arm.model, d, s.arm.qbar);
    double alpha_qbar = 1e9;
    for (int i = 0; i < s.arm.model->num_primitives(); ++i) {
      alpha_qbar = std::min(alpha_qbar, ComputeScaling(s.arm.model->shapes[i], d.X_WP[i], s.obstacles[0].shapes[0], board.X_WO).alpha);
    }
    EXPECT_LT(alpha_qbar, 1.0) << c.name;
    // ... and an escape exists nearby.
    std::srand(1);
    int clear = 0;
    for (int it = 0; it < 20000; ++it) {
      const Eigen::VectorXd q = (s.arm.qbar + 0.5 * Eigen::VectorXd::Random(7)).cwiseMax(lo).cwiseMin(hi);
      ForwardKinematics(*s.arm.model, d, q);
      bool ok = true;
      for (int i = 0; ok && i < s.arm.model->num_primitives(); ++i) {
        const double rel = d.X_WP[i].translation()[c.axis] - board.X_WO.translation()[c.axis];
        ok = c.side * rel > 0 &&
             ComputeScaling(s.arm.model->shapes[i], d.X_WP[i], s.obstacles[0].shapes[0], board.X_WO).alpha > 1.1;
      }
      clear += ok;
    }
    EXPECT_GT(clear, 100) << c.name;
    std::printf("%s: %d of 20000 configurations within 0.5 rad of qbar clear the stopped board\n", c.name, clear);
  }
}

}  // namespace
}  // namespace tvcbf::sim
