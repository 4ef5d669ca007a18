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

namespace tvcbf::sim {
namespace {

// ------------------------------------------------------------------ robots from URDF (docs/robots.md)

// The FR3 from its URDF's <collision> elements (cylinders with end-cap
// spheres, fused into capsules) runs exactly as from the robot file.
TEST(ArmFromUrdf, Fr3UrdfReproducesTheRobotFile) {
  const std::vector<std::string> urdf = {"robot.model=../models/fr3/fr3.urdf", "robot.base_link=fr3_link0",
                                         "robot.tip_link=fr3_hand_tcp"};
  for (const char* name : {"fr3_board_top", "fr3_two_boxes"}) {
    for (const char* plant : {"plant=kinematic", "plant=mujoco"}) {
      if (std::string(plant) == "plant=mujoco" && !HaveMujoco()) continue;
      std::vector<std::string> a = {plant, "duration=2.0"}, b = a;
      b.insert(b.end(), urdf.begin(), urdf.end());
      const Scenario sa = Load(name, a), sb = Load(name, b);
      ASSERT_EQ(sa.arm.model->num_primitives(), sb.arm.model->num_primitives());
      for (int i = 0; i < sa.arm.model->num_primitives(); ++i) {
        EXPECT_EQ(sa.arm.model->attachments[i].name, sb.arm.model->attachments[i].name);
        EXPECT_EQ(sa.arm.model->shapes[i].type(), sb.arm.model->shapes[i].type());
      }
      const RunResult ra = RunScenario(sa), rb = RunScenario(sb);
      ASSERT_EQ(ra.log.columns, rb.log.columns);
      ASSERT_EQ(ra.log.data.size(), rb.log.data.size());
      const int timing = ra.log.column("step_us");
      size_t differing = 0;
      for (size_t k = 0; k < ra.log.data.size(); ++k) {
        if (static_cast<int>(k % ra.log.columns.size()) == timing) continue;
        differing += ra.log.data[k] != rb.log.data[k];  // bit for bit
      }
      EXPECT_EQ(differing, 0u) << name << " " << plant;
      EXPECT_EQ(ra.summary.min_distance, rb.summary.min_distance);
    }
  }
}

// robot.collision: a robot-file YAML whose primitives replace the URDF's of
// the same name and add the others.
TEST(ArmFromUrdf, CollisionFileReplacesAndAdds) {
  const std::vector<std::string> urdf = {"robot.model=../models/fr3/fr3.urdf", "robot.base_link=fr3_link0",
                                         "robot.tip_link=fr3_hand_tcp"};
  std::vector<std::string> same = urdf;
  same.push_back("robot.collision=../models/fr3/collision.yaml");
  const Scenario a = Load("fr3_board_top"), b = Load("fr3_board_top", same);
  ASSERT_EQ(a.arm.model->num_primitives(), b.arm.model->num_primitives());  // every name replaced, none added
  const std::string extra = ::testing::TempDir() + "/tvcbf_collision_extra.yaml";
  {
    std::FILE* f = std::fopen(extra.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "primitives:\n"
                    "  - {name: hand, link: fr3_hand, type: sphere, radius: 0.2, position: [0, 0, 0.05]}\n"
                    "  - {name: tool, link: fr3_hand_tcp, type: box, size: [0.05, 0.05, 0.1]}\n");
    std::fclose(f);
  }
  std::vector<std::string> more = urdf;
  more.push_back("robot.collision=" + extra);
  const Scenario c = Load("fr3_board_top", more);
  const RobotModel& m = *c.arm.model;
  ASSERT_EQ(m.num_primitives(), a.arm.model->num_primitives() + 1);
  const int hand = m.num_primitives() - 2;
  EXPECT_EQ(m.attachments[hand].name, "hand");
  EXPECT_DOUBLE_EQ(m.shapes[hand].radius(), 0.2);  // replaced in place
  EXPECT_EQ(m.attachments.back().name, "tool");   // added
  EXPECT_EQ(m.shapes.back().type(), ShapeType::kBox);
  EXPECT_EQ(m.attachments.back().frame, m.chain.FrameIndex("fr3_hand_tcp"));
}

// The UR5e (our URDF: capsules written the franka way and a mesh wrist)
// stays clear on both plants, and a still arm is struck.
class Ur5eScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(Ur5eScenario, StillArmIsStruckFilteredArmIsNot) {
  const Scenario s = Load(GetParam());
  EXPECT_EQ(s.arm.model->chain.nq(), 6);
  int polytopes = 0, capsules = 0;
  for (const Shape& shape : s.arm.model->shapes) {
    polytopes += shape.type() == ShapeType::kPolytope;
    capsules += shape.type() == ShapeType::kCapsule;
  }
  EXPECT_GE(polytopes, 1);
  EXPECT_GE(capsules, 4);
  const RunResult still = RunScenario(Load(GetParam(), {"controller.type=none"}));
  EXPECT_TRUE(still.summary.collided);
  for (const char* plant : {"plant=kinematic", "plant=mujoco"}) {
    if (std::string(plant) == "plant=mujoco" && !HaveMujoco()) continue;
    const RunResult ours = RunScenario(Load(GetParam(), {plant}));
    EXPECT_FALSE(ours.summary.collided) << plant << ": first collision at " << ours.summary.first_collision_time;
    EXPECT_GE(ours.summary.min_h_true, 0.0) << plant;
    ASSERT_TRUE(ours.summary.arm.has_value());
    EXPECT_GT(ours.summary.arm->self_pairs, 0);
    EXPECT_GT(ours.summary.arm->min_self_distance, 0.0) << plant;
    EXPECT_EQ(ours.summary.status_counts.count("fallback"), 0u) << plant;
  }
}

INSTANTIATE_TEST_SUITE_P(Ur5e, Ur5eScenario, ::testing::Values("ur5e_board_top", "ur5e_two_boxes", "ur5e_bracket"));

// An obstacle given as a mesh: the controller uses its hull, FCL the mesh.
TEST(MeshObstacle, HullForTheControllerMeshForTheTruth) {
  const Scenario s = Load("ur5e_bracket");
  ASSERT_EQ(s.obstacles.size(), 1u);
  const ObstacleSpec& o = s.obstacles[0];
  ASSERT_EQ(o.meshes.size(), 1u);
  ASSERT_NE(o.meshes[0], nullptr);
  EXPECT_EQ(o.shapes[0].type(), ShapeType::kPolytope);
  // Every mesh vertex (body frame) is inside the hull polytope.
  for (const Eigen::Vector3d& v : o.meshes[0]->vertices) EXPECT_LE(o.shapes[0].Gauge(v), 1 + 1e-9);
  const RunResult ours = RunScenario(s);
  ASSERT_TRUE(ours.summary.max_hull_gap.has_value());
  // The L's inner corner: the mesh is farther than its hull somewhere along the run.
  EXPECT_GT(*ours.summary.max_hull_gap, 0.01);
  // No mesh obstacle: no gap reported.
  EXPECT_FALSE(RunScenario(Load("ur5e_two_boxes", {"duration=0.1"})).summary.max_hull_gap.has_value());
}

// Self-collision rows hold an arm off itself: the UR5e driven toward a
// folded configuration (elbow closing onto the shoulder), no obstacles.
TEST(SelfCollision, RowsHoldAFoldingArmOff) {
  const std::vector<std::string> fold = {"obstacles=[]", "robot.qbar=[0, -1.5707963267948966, 3.1, -1.5707963267948966, -1.5707963267948966, 0]",
                                         "robot.q0=[0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0]",
                                         "robot.kp=3.0", "duration=3.0"};
  std::vector<std::string> off = fold;
  off.push_back("robot.self_collision=false");
  const Scenario s_off = Load("ur5e_board_top", off);
  // Without the rows the folded target puts the forearm into the upper arm.
  RobotData d(*s_off.arm.model);
  ForwardKinematics(*s_off.arm.model, d, s_off.arm.qbar);
  double min_alpha = 1e9;
  const RobotModel& m = *s_off.arm.model;
  for (int a = 0; a < m.num_primitives(); ++a) {
    for (int b = a + 1; b < m.num_primitives(); ++b) {
      if (std::abs(m.chain.frame(m.attachments[a].frame).num_supporting - m.chain.frame(m.attachments[b].frame).num_supporting) < 2) continue;
      min_alpha = std::min(min_alpha, ComputeScaling(m.shapes[a], d.X_WP[a], m.shapes[b], d.X_WP[b]).alpha);
    }
  }
  ASSERT_LT(min_alpha, 1.0) << "the folded target must be self-colliding for this test";
  const RunResult without = RunScenario(s_off);
  EXPECT_EQ(without.summary.arm->self_pairs, 0);
  // With the rows, the pairs chosen at the unfolded start (qbar is the folded target).
  Scenario s_on = Load("ur5e_board_top", fold);
  s_on.arm.self_collision_q = s_on.arm.q0;
  ASSERT_GT(SelfCollisionPairs(s_on.arm).size(), 0u);
  const RunResult with_rows = RunScenario(s_on);
  ASSERT_TRUE(with_rows.summary.arm.has_value());
  EXPECT_GT(with_rows.summary.arm->self_pairs, 0);
  EXPECT_GT(with_rows.summary.arm->min_self_distance, 0.0) << with_rows.summary.arm->min_self_pair;
  EXPECT_GE(with_rows.summary.arm->min_h_self, -1e-3);
  // The same pairs' true distance at the end of the run without rows: in contact.
  auto final_q = [](const RunResult& r) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = r.log.at(r.log.rows() - 1, r.log.column("q" + std::to_string(i)));
    return q;
  };
  ForwardKinematics(m, d, final_q(without));
  double min_alpha_end = 1e9;
  for (const SelfCollisionPair& p : SelfCollisionPairs(s_on.arm)) {
    min_alpha_end = std::min(min_alpha_end, ComputeScaling(m.shapes[p.a], d.X_WP[p.a], m.shapes[p.b], d.X_WP[p.b]).alpha);
  }
  EXPECT_LT(min_alpha_end, 1.0) << "without the rows the arm folds into itself";
  EXPECT_LT(final_q(with_rows)[2], final_q(without)[2] - 0.1) << "the rows stop the elbow short of the fold";
}

// An SRDF's <disable_collisions> removes the pairs of those links.
TEST(SelfCollision, SrdfDisablesLinkPairs) {
  const Scenario s = Load("ur5e_board_top");
  const std::vector<SelfCollisionPair> all = SelfCollisionPairs(s.arm);
  ASSERT_FALSE(all.empty());
  const RobotModel& m = *s.arm.model;
  const std::string a = m.chain.frame(m.attachments[all[0].a].frame).name, b = m.chain.frame(m.attachments[all[0].b].frame).name;
  const std::string srdf = ::testing::TempDir() + "/tvcbf_test.srdf";
  {
    std::FILE* f = std::fopen(srdf.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "<robot name=\"ur5e\">\n  <disable_collisions link1=\"%s\" link2=\"%s\" reason=\"Never\"/>\n"
                    "  <disable_collisions link1=\"gripper_finger\" link2=\"%s\" reason=\"off the chain\"/>\n</robot>\n",
                 b.c_str(), a.c_str(), a.c_str());
    std::fclose(f);
  }
  const Scenario t = Load("ur5e_board_top", {"robot.srdf=" + srdf});
  ASSERT_EQ(t.arm.self_collision_disabled.size(), 2u);
  const std::vector<SelfCollisionPair> some = SelfCollisionPairs(t.arm);
  size_t between = 0;
  for (const SelfCollisionPair& p : all) {
    between += (m.attachments[p.a].frame == m.attachments[all[0].a].frame && m.attachments[p.b].frame == m.attachments[all[0].b].frame) ||
               (m.attachments[p.b].frame == m.attachments[all[0].a].frame && m.attachments[p.a].frame == m.attachments[all[0].b].frame);
  }
  EXPECT_EQ(some.size(), all.size() - between);
  EXPECT_TRUE(SelfCollisionPairs([&] { ArmSpec off = s.arm; off.self_collision = false; return off; }()).empty());
}

// The joint-space inertia diagonal (servo-gain defaults) against MuJoCo's
// mass matrix of the same model (minus the joints' armature).
TEST(ArmDefaults, JointInertiaMatchesMujocoMassMatrix) {
  if (!HaveMujoco()) GTEST_SKIP() << "built without MuJoCo (TVCBF_WITH_MUJOCO=OFF)";
  for (const char* name : {"fr3_board_top", "ur5e_board_top"}) {
    const Scenario s = Load(name);
    const RobotModel& m = *s.arm.model;
    ChainData d(m.chain);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = s.arm.qbar + 0.4 * Eigen::VectorXd::Random(m.chain.nq());
      ForwardKinematics(m.chain, d, q);
      Eigen::VectorXd ours(m.chain.nq());
      JointInertiaDiagonal(m.chain, d, ours);
      const Eigen::VectorXd mj = MujocoMassMatrixDiagonal(s, q) - Eigen::VectorXd::Constant(m.chain.nq(), ArmSpec::kServoArmature);
      EXPECT_LT((ours - mj).cwiseAbs().maxCoeff(), 1e-9 * (1 + mj.cwiseAbs().maxCoeff())) << name << "\n" << ours.transpose() << "\n" << mj.transpose();
    }
  }
}

// Scenarios that give no servo gains or acceleration limit get them from the
// URDF (ArmSpec's rule); the FR3 scenarios give theirs.
TEST(ArmDefaults, DerivedFromInertiaAndEffort) {
  const Scenario s = Load("ur5e_board_top");
  ChainData d(s.arm.model->chain);
  ForwardKinematics(s.arm.model->chain, d, s.arm.qbar);
  Eigen::VectorXd I(6);
  JointInertiaDiagonal(s.arm.model->chain, d, I);
  const Eigen::VectorXd effort = s.arm.model->chain.EffortLimits();
  for (int i = 0; i < 6; ++i) {
    const double Ii = I[i] + ArmSpec::kServoArmature, w = ArmSpec::kServoOmega;
    EXPECT_DOUBLE_EQ(s.arm.servo_kp[i], Ii * w * w);
    EXPECT_DOUBLE_EQ(s.arm.servo_kd[i], 2 * ArmSpec::kServoZeta * w * Ii);
    EXPECT_DOUBLE_EQ(s.arm.qddot_max[i], std::clamp(ArmSpec::kEffortShare * effort[i] / Ii, ArmSpec::kMinQddotMax, ArmSpec::kMaxQddotMax));
  }
  const Scenario f = Load("fr3_board_top");
  EXPECT_DOUBLE_EQ(f.arm.servo_kp[0], 600);
  EXPECT_DOUBLE_EQ(f.arm.qddot_max[0], 10);
}

}  // namespace
}  // namespace tvcbf::sim
