// Serial-chain kinematics: forward kinematics of the FR3 against the
// modified-DH product written out independently here, Jacobians against
// central finite differences and against KDL (built by kdl_parser from the
// same URDF), the same for the UR5e-class arm (models/ur5e/ur5e.urdf)
// against its standard-DH product and KDL, the URDF loader's error cases, and
// the model's validation.
#include "tvcbf/kinematics/serial_chain.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "tvcbf/io/urdf_loader.h"

namespace tvcbf {
namespace {

const std::string kUrdf = std::string(TVCBF_SOURCE_DIR) + "/models/fr3/fr3.urdf";
constexpr double kPi = 3.14159265358979323846;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// ------------------------------------------------------------------ the independent reference

// Modified (Craig) DH, facts.md section 3: T = Rot_x(alpha) Trans_x(a) Rot_z(theta) Trans_z(d).
struct DhRow {
  double a, d, alpha;
};
constexpr DhRow kDh[8] = {{0, 0.333, 0},           {0, 0, -kPi / 2},   {0, 0.316, kPi / 2},
                          {0.0825, 0, kPi / 2},    {-0.0825, 0.384, -kPi / 2}, {0, 0, kPi / 2},
                          {0.088, 0, kPi / 2},     {0, 0.107, 0}};

Eigen::Matrix4d RotX(double t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(1, 1) = std::cos(t), T(1, 2) = -std::sin(t), T(2, 1) = std::sin(t), T(2, 2) = std::cos(t);
  return T;
}
Eigen::Matrix4d RotZ(double t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 0) = std::cos(t), T(0, 1) = -std::sin(t), T(1, 0) = std::sin(t), T(1, 1) = std::cos(t);
  return T;
}
Eigen::Matrix4d Trans(double x, double y, double z) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = x, T(1, 3) = y, T(2, 3) = z;
  return T;
}
Eigen::Matrix4d Dh(const DhRow& r, double theta) {
  return RotX(r.alpha) * Trans(r.a, 0, 0) * RotZ(theta) * Trans(0, 0, r.d);
}

// T_0,k for k = 1..7 (link k), 8 (flange), 9 (hand), 10 (hand_tcp).
std::vector<Eigen::Matrix4d> DhFrames(const Eigen::VectorXd& q) {
  std::vector<Eigen::Matrix4d> T(11, Eigen::Matrix4d::Identity());
  for (int k = 1; k <= 8; ++k) T[k] = T[k - 1] * Dh(kDh[k - 1], k <= 7 ? q[k - 1] : 0.0);
  T[9] = T[8] * RotZ(-kPi / 4);
  T[10] = T[9] * Trans(0, 0, 0.1034);
  return T;
}

const char* const kFrameNames[11] = {"fr3_link0", "fr3_link1", "fr3_link2", "fr3_link3", "fr3_link4", "fr3_link5",
                                     "fr3_link6", "fr3_link7", "fr3_link8", "fr3_hand",  "fr3_hand_tcp"};

Eigen::VectorXd Qbar() {
  Eigen::VectorXd q(7);
  q << 0, -kPi / 4, 0, -3 * kPi / 4, 0, kPi / 2, kPi / 4;
  return q;
}

// Uniform within the joint limits widened by `margin` on each side (FK and
// Jacobians are defined everywhere).
Eigen::VectorXd RandomQ(const ChainModel& m, std::mt19937& rng, double margin = 0.3) {
  Eigen::VectorXd q(m.nq());
  for (int i = 0; i < m.nq(); ++i) {
    const JointLimits& L = m.joint(i).limits;
    q[i] = std::uniform_real_distribution<double>(L.q_min - margin, L.q_max + margin)(rng);
  }
  return q;
}

// The authors' primitives (facts.md section 3), built here independently of
// the robot-file loader: capsule segments along link z.
RobotModel Fr3Robot() {
  RobotModel robot(io::ChainFromUrdfFile(kUrdf, "fr3_link0", "fr3_hand_tcp"));
  const Eigen::Matrix3d x_to_z = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  struct Cap {
    const char* link;
    Eigen::Vector3d offset;
    double radius, length;
  };
  const Cap caps[] = {{"fr3_link3", {0, 0, -0.145}, 0.09, 0.15}, {"fr3_link4", {0, 0, 0}, 0.09, 0.12},
                      {"fr3_link5", {0, 0, -0.26}, 0.09, 0.10},  {"fr3_link5", {0, 0.08, -0.13}, 0.055, 0.14},
                      {"fr3_link6", {0, 0, -0.03}, 0.08, 0.06},  {"fr3_link7", {0, 0, 0.01}, 0.07, 0.14}};
  for (const Cap& c : caps) {
    robot.AddPrimitive(Shape::Capsule(c.radius, c.length), robot.chain.FrameIndex(c.link), Pose(c.offset, x_to_z), c.link);
  }
  robot.AddPrimitive(Shape::Sphere(0.12), robot.chain.FrameIndex("fr3_hand"),
                     Pose(Eigen::Vector3d(0, 0, 0.04), Eigen::Matrix3d::Identity()), "hand");
  return robot;
}

// log(R) as a rotation vector.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// ------------------------------------------------------------------ the loaded model

TEST(Fr3Urdf, LoadsTheChain) {
  const ChainModel m = io::ChainFromUrdfFile(kUrdf, "fr3_link0", "fr3_hand_tcp");
  ASSERT_EQ(m.nq(), 7);
  ASSERT_EQ(m.num_frames(), 11);
  for (int k = 0; k < 11; ++k) EXPECT_EQ(m.frame(k).name, kFrameNames[k]);
  const double lo[7] = {-2.3093, -1.5133, -2.4937, -2.7478, -2.4800, 0.8521, -2.6895};
  const double hi[7] = {2.3093, 1.5133, 2.4937, -0.4461, 2.4800, 4.2094, 2.6895};
  const double v[7] = {2.0, 1.0, 1.5, 1.25, 3.0, 1.5, 3.0};
  const double tau[7] = {87, 87, 87, 87, 12, 12, 12};
  for (int i = 0; i < 7; ++i) {
    const ChainJoint& j = m.joint(i);
    EXPECT_EQ(j.name, "fr3_joint" + std::to_string(i + 1));
    EXPECT_EQ(j.type, JointType::kRevolute);
    EXPECT_EQ(j.axis, Eigen::Vector3d::UnitZ());
    EXPECT_EQ(j.limits.q_min, lo[i]);
    EXPECT_EQ(j.limits.q_max, hi[i]);
    EXPECT_EQ(j.limits.v_max, v[i]);
    EXPECT_EQ(j.limits.effort, tau[i]);
    EXPECT_EQ(j.frame, i + 1);
  }
  EXPECT_EQ(m.frame(8).joint, -1);
  EXPECT_EQ(m.frame(10).num_supporting, 7);
  EXPECT_EQ(m.frame(3).num_supporting, 3);
  EXPECT_EQ(m.VelocityLimits()[3], 1.25);
  // Inertials are kept (links 0-7 and the hand have mass, the flange and TCP none).
  EXPECT_NEAR(m.frame(5).inertial.mass, 2.6, 0);
  EXPECT_EQ(m.frame(8).inertial.mass, 0);
  EXPECT_EQ(m.frame(5).inertial.com, Eigen::Vector3d(0, 0.04, -0.11));
}

TEST(Fr3Urdf, ForwardKinematicsMatchesTheDhProduct) {
  const ChainModel m = io::ChainFromUrdfFile(kUrdf, "fr3_link0", "fr3_hand_tcp");
  ChainData d(m);
  std::mt19937 rng(1);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? Qbar() : RandomQ(m, rng);
    ForwardKinematics(m, d, q);
    const auto T = DhFrames(q);
    for (int k = 0; k < 11; ++k) {
      const int f = m.FrameIndex(kFrameNames[k]);
      worst = std::max(worst, (d.X_WF[f].translation() - T[k].block<3, 1>(0, 3)).cwiseAbs().maxCoeff());
      worst = std::max(worst, (d.X_WF[f].rotation() - T[k].block<3, 3>(0, 0)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-14);
  std::cout << "vs modified-DH product (200 configurations, 11 frames): " << worst << "\n";
}

TEST(Fr3Urdf, BasePosePlacesTheChain) {
  ChainModel m = io::ChainFromUrdfFile(kUrdf, "fr3_link0", "fr3_hand");
  const Pose X_WB(Eigen::Vector3d(0.3, -0.2, 0.8), Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix());
  ChainData d0(m);
  ForwardKinematics(m, d0, Qbar());
  m.set_base_pose(X_WB);
  ChainData d(m);
  ForwardKinematics(m, d, Qbar());
  const int hand = m.FrameIndex("fr3_hand");
  EXPECT_LT((d.X_WF[hand].translation() - X_WB.ToWorld(d0.X_WF[hand].translation())).norm(), 1e-15);
  EXPECT_LT((d.X_WF[hand].rotation() - X_WB.rotation() * d0.X_WF[hand].rotation()).norm(), 1e-15);
}

TEST(Fr3Urdf, NominalPose) {
  const ChainModel m = io::ChainFromUrdfFile(kUrdf, "fr3_link0", "fr3_hand_tcp");
  ChainData d(m);
  ForwardKinematics(m, d, Qbar());
  const Pose& hand = d.X_WF[m.FrameIndex("fr3_hand")];
  const Pose& flange = d.X_WF[m.FrameIndex("fr3_link8")];
  const Pose& tcp = d.X_WF[m.FrameIndex("fr3_hand_tcp")];
  // The well-known Panda / FR3 "ready" pose: flange about 0.307 m in front of
  // the base and 0.590 m up, pointing down, hand axes aligned with the base
  // (x forward, z down).
  EXPECT_NEAR(hand.translation().x(), 0.306890567, 1e-9);
  EXPECT_NEAR(hand.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(hand.translation().z(), 0.590282052, 1e-9);
  EXPECT_LT((flange.translation() - hand.translation()).norm(), 1e-15);
  EXPECT_LT((hand.rotation() - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(tcp.translation().z(), 0.590282052 - 0.1034, 1e-9);
  std::cout << "qbar: hand at [" << hand.translation().transpose() << "], TCP at [" << tcp.translation().transpose() << "]\n";
}

// ------------------------------------------------------------------ Jacobians

TEST(Fr3Jacobian, MatchesCentralDifferencesForEveryPrimitive) {
  const RobotModel robot = Fr3Robot();
  RobotData d(robot), dp(robot), dm(robot);
  std::mt19937 rng(2);
  Matrix6Xd J(6, 7), Jfd(6, 7);
  const double h = 1e-6;
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? Qbar() : RandomQ(robot.chain, rng);
    ForwardKinematics(robot, d, q);
    for (int i = 0; i < robot.num_primitives(); ++i) {
      PrimitiveJacobian(robot, d, i, J);
      for (int k = 0; k < 7; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        ForwardKinematics(robot, dp, qp);
        ForwardKinematics(robot, dm, qm);
        const Pose& P = d.X_WP[i];
        Jfd.col(k).head<3>() = (dp.X_WP[i].translation() - dm.X_WP[i].translation()) / (2 * h);
        Jfd.col(k).tail<3>() =
            (LogSO3(dp.X_WP[i].rotation() * P.rotation().transpose()) - LogSO3(dm.X_WP[i].rotation() * P.rotation().transpose())) / (2 * h);
      }
      worst = std::max(worst, (J - Jfd).cwiseAbs().maxCoeff());
      // Joints after the primitive's link do not move it.
      const int n = robot.chain.frame(robot.attachments[i].frame).num_supporting;
      if (n < 7) {
        EXPECT_EQ(J.rightCols(7 - n).cwiseAbs().maxCoeff(), 0.0) << i;
      }
    }
  }
  EXPECT_LT(worst, 1e-8);
  std::cout << "vs central differences (50 configurations, 7 primitives): " << worst << "\n";
}

TEST(Fr3Jacobian, PrimitivePosesAreLinkPosesTimesAttachments) {
  const RobotModel robot = Fr3Robot();
  RobotData d(robot);
  ForwardKinematics(robot, d, Qbar());
  for (int i = 0; i < robot.num_primitives(); ++i) {
    const PrimitiveAttachment& a = robot.attachments[i];
    const Pose& L = d.chain.X_WF[a.frame];
    EXPECT_LT((d.X_WP[i].translation() - L.ToWorld(a.X_LP.translation())).norm(), 1e-15);
    EXPECT_LT((d.X_WP[i].rotation() - L.rotation() * a.X_LP.rotation()).norm(), 1e-15);
  }
  // Capsule body x is link z.
  const Pose& L3 = d.chain.X_WF[robot.chain.FrameIndex("fr3_link3")];
  EXPECT_LT((d.X_WP[0].rotation().col(0) - L3.rotation().col(2)).norm(), 1e-15);
}

KDL::Frame ToKdl(const Pose& X) {
  const Eigen::Matrix3d& R = X.rotation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z()));
}

TEST(Fr3Kdl, ForwardKinematicsAndJacobiansMatchKdl) {
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(kUrdf, tree));
  const RobotModel robot = Fr3Robot();
  RobotData d(robot);

  KDL::Chain hand_chain;
  ASSERT_TRUE(tree.getChain("fr3_link0", "fr3_hand", hand_chain));
  ASSERT_EQ(hand_chain.getNrOfJoints(), 7u);
  KDL::ChainFkSolverPos_recursive hand_fk(hand_chain);
  KDL::ChainJntToJacSolver hand_jac(hand_chain);

  // One KDL chain per primitive: base -> the primitive's link, plus a fixed
  // segment to the primitive's frame, so KDL's reference point (the tip) is
  // the primitive's origin.
  std::vector<KDL::Chain> chains(robot.num_primitives());
  std::vector<std::unique_ptr<KDL::ChainJntToJacSolver>> solvers;
  for (int i = 0; i < robot.num_primitives(); ++i) {
    const PrimitiveAttachment& a = robot.attachments[i];
    ASSERT_TRUE(tree.getChain("fr3_link0", robot.chain.frame(a.frame).name, chains[i]));
    chains[i].addSegment(KDL::Segment("primitive", KDL::Joint(KDL::Joint::None), ToKdl(a.X_LP)));
    solvers.push_back(std::make_unique<KDL::ChainJntToJacSolver>(chains[i]));
  }

  std::mt19937 rng(3);
  Matrix6Xd J(6, 7);
  const int hand = robot.chain.FrameIndex("fr3_hand");
  double worst_fk = 0, worst_jac = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? Qbar() : RandomQ(robot.chain, rng);
    ForwardKinematics(robot, d, q);
    KDL::JntArray qk(7);
    qk.data = q;

    KDL::Frame F;
    ASSERT_GE(hand_fk.JntToCart(qk, F), 0);
    const Pose& H = d.chain.X_WF[hand];
    for (int r = 0; r < 3; ++r) {
      worst_fk = std::max(worst_fk, std::abs(F.p(r) - H.translation()[r]));
      for (int c = 0; c < 3; ++c) worst_fk = std::max(worst_fk, std::abs(F.M(r, c) - H.rotation()(r, c)));
    }
    KDL::Jacobian Jk(7);
    ASSERT_GE(hand_jac.JntToJac(qk, Jk), 0);
    FrameJacobian(robot.chain, d.chain, hand, J);
    worst_jac = std::max(worst_jac, (J - Jk.data).cwiseAbs().maxCoeff());

    for (int i = 0; i < robot.num_primitives(); ++i) {
      const int nj = static_cast<int>(chains[i].getNrOfJoints());
      KDL::JntArray qi(nj);
      qi.data = q.head(nj);
      KDL::Jacobian Ji(nj);
      ASSERT_GE(solvers[i]->JntToJac(qi, Ji), 0);
      PrimitiveJacobian(robot, d, i, J);
      worst_jac = std::max(worst_jac, (J.leftCols(nj) - Ji.data).cwiseAbs().maxCoeff());
      if (nj < 7) worst_jac = std::max(worst_jac, J.rightCols(7 - nj).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_fk, 1e-10);
  EXPECT_LT(worst_jac, 1e-10);
  std::cout << "vs KDL (100 configurations): FK " << worst_fk << ", Jacobians " << worst_jac << "\n";
}

// ------------------------------------------------------------------ the UR5e-class arm

const std::string kUr5eUrdf = std::string(TVCBF_SOURCE_DIR) + "/models/ur5e/ur5e.urdf";

// Standard DH, facts.md section 4: T = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha).
constexpr DhRow kUrDh[6] = {{0, 0.1625, kPi / 2}, {-0.425, 0, 0},      {-0.3922, 0, 0},
                            {0, 0.1333, kPi / 2}, {0, 0.0997, -kPi / 2}, {0, 0.0996, 0}};

Eigen::Matrix4d StandardDh(const DhRow& r, double theta) {
  return RotZ(theta) * Trans(0, 0, r.d) * Trans(r.a, 0, 0) * RotX(r.alpha);
}

// DH frames T_0,k for k = 0..6 (the full product T_0,6 is the flange).
std::vector<Eigen::Matrix4d> UrDhFrames(const Eigen::VectorXd& q) {
  std::vector<Eigen::Matrix4d> T(7, Eigen::Matrix4d::Identity());
  for (int k = 1; k <= 6; ++k) T[k] = T[k - 1] * StandardDh(kUrDh[k - 1], q[k - 1]);
  return T;
}

const char* const kUrFrameNames[8] = {"ur5e_base_link", "ur5e_link1", "ur5e_link2", "ur5e_link3",
                                      "ur5e_link4",     "ur5e_link5", "ur5e_link6", "ur5e_tool0"};

// What each URDF frame should be, from the DH frames: link k is DH frame k-1
// turned by theta_k and moved d_k along joint k's axis (the URDF frame sits on
// its joint's axis); tool0 is DH frame 6.
std::vector<Eigen::Matrix4d> UrExpectedFrames(const Eigen::VectorXd& q) {
  const auto T = UrDhFrames(q);
  std::vector<Eigen::Matrix4d> F(8);
  F[0] = T[0];
  for (int k = 1; k <= 6; ++k) F[k] = T[k - 1] * RotZ(q[k - 1]) * Trans(0, 0, kUrDh[k - 1].d);
  F[7] = T[6];
  return F;
}

Eigen::VectorXd Ur5eHome() {
  Eigen::VectorXd q(6);
  q << 0, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0;
  return q;
}

ChainModel Ur5eChain() { return io::ChainFromUrdfFile(kUr5eUrdf, "ur5e_base_link", "ur5e_tool0"); }

TEST(Ur5eUrdf, LoadsTheChain) {
  const ChainModel m = Ur5eChain();
  ASSERT_EQ(m.nq(), 6);
  ASSERT_EQ(m.num_frames(), 8);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(m.frame(k).name, kUrFrameNames[k]);
  const double tau[6] = {150, 150, 150, 28, 28, 28};
  for (int i = 0; i < 6; ++i) {
    const ChainJoint& j = m.joint(i);
    EXPECT_EQ(j.name, "ur5e_joint" + std::to_string(i + 1));
    EXPECT_EQ(j.type, JointType::kRevolute);
    EXPECT_EQ(j.axis, Eigen::Vector3d::UnitZ());
    EXPECT_EQ(j.limits.q_min, -2 * kPi);
    EXPECT_EQ(j.limits.q_max, 2 * kPi);
    EXPECT_EQ(j.limits.v_max, kPi);
    EXPECT_EQ(j.limits.effort, tau[i]);
    EXPECT_EQ(j.frame, i + 1);
  }
  EXPECT_EQ(m.frame(7).joint, -1);
  EXPECT_EQ(m.frame(7).num_supporting, 6);
  // Every link of the chain has a mass and a positive definite inertia
  // satisfying the triangle inequalities (MuJoCo's check); tool0 has none.
  const double mass[7] = {4.0, 3.761, 8.058, 2.846, 1.370, 1.300, 0.365};
  for (int k = 0; k < 7; ++k) {
    SCOPED_TRACE(kUrFrameNames[k]);
    const LinkInertial& in = m.frame(k).inertial;
    EXPECT_EQ(in.mass, mass[k]);
    const Eigen::Matrix3d& I = in.inertia;
    EXPECT_LT((I - I.transpose()).cwiseAbs().maxCoeff(), 1e-18);
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    EXPECT_GT(ev.minCoeff(), 0.0);
    EXPECT_GE(ev[0] + ev[1], ev[2]);
  }
  EXPECT_EQ(m.frame(7).inertial.mass, 0);
  EXPECT_EQ(m.frame(2).inertial.com, Eigen::Vector3d(-0.2125, 0, 0.138));
}

TEST(Ur5eUrdf, ForwardKinematicsMatchesTheStandardDhProduct) {
  const ChainModel m = Ur5eChain();
  ChainData d(m);
  std::mt19937 rng(4);
  double worst = 0, worst_flange = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? Ur5eHome() : RandomQ(m, rng);
    ForwardKinematics(m, d, q);
    const auto F = UrExpectedFrames(q);
    for (int k = 0; k < 8; ++k) {
      const int f = m.FrameIndex(kUrFrameNames[k]);
      worst = std::max(worst, (d.X_WF[f].translation() - F[k].block<3, 1>(0, 3)).cwiseAbs().maxCoeff());
      worst = std::max(worst, (d.X_WF[f].rotation() - F[k].block<3, 3>(0, 0)).cwiseAbs().maxCoeff());
    }
    // The flange is the plain DH product T_1 ... T_6.
    const Eigen::Matrix4d T06 = UrDhFrames(q)[6];
    const Pose& tool = d.X_WF[m.FrameIndex("ur5e_tool0")];
    worst_flange = std::max(worst_flange, (tool.translation() - T06.block<3, 1>(0, 3)).cwiseAbs().maxCoeff());
    worst_flange = std::max(worst_flange, (tool.rotation() - T06.block<3, 3>(0, 0)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-14);
  EXPECT_LT(worst_flange, 1e-14);
  std::cout << "UR5e vs standard-DH product (200 configurations, 8 frames): " << worst << ", tool0 vs T_0,6: " << worst_flange
            << "\n";
}

TEST(Ur5eUrdf, HomePose) {
  const ChainModel m = Ur5eChain();
  ChainData d(m);
  ForwardKinematics(m, d, Ur5eHome());
  const Pose& tool = d.X_WF[m.FrameIndex("ur5e_tool0")];
  // Upper arm straight up, forearm along -x, wrist 1 out along -y by d4, the
  // tool hanging down: (a_3 - d_5, -d_4, d_1 - a_2 - d_6) = (-0.3922 - 0.0997, -0.1333, 0.1625 + 0.425 - 0.0996).
  EXPECT_NEAR(tool.translation().x(), -0.4919, 1e-12);
  EXPECT_NEAR(tool.translation().y(), -0.1333, 1e-12);
  EXPECT_NEAR(tool.translation().z(), 0.4879, 1e-12);
  Eigen::Matrix3d R;
  R << 0, 1, 0, 1, 0, 0, 0, 0, -1;  // x along +y, z down
  EXPECT_LT((tool.rotation() - R).cwiseAbs().maxCoeff(), 1e-12);
  const Pose& wrist2 = d.X_WF[m.FrameIndex("ur5e_link5")];
  EXPECT_LT((wrist2.translation() - Eigen::Vector3d(-0.4919, -0.1333, 0.5875)).norm(), 1e-12);
  std::cout << "UR5e home: tool0 at [" << tool.translation().transpose() << "], wrist 2 at [" << wrist2.translation().transpose()
            << "]\n";
}

TEST(Ur5eKdl, FramePosesAndJacobiansMatchKdl) {
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(kUr5eUrdf, tree));
  const ChainModel m = Ur5eChain();
  ChainData d(m);
  // One KDL chain per frame: base -> that link (KDL's reference point is the tip).
  std::vector<KDL::Chain> chains(8);
  std::vector<std::unique_ptr<KDL::ChainFkSolverPos_recursive>> fk;
  std::vector<std::unique_ptr<KDL::ChainJntToJacSolver>> jac;
  for (int k = 1; k < 8; ++k) {
    ASSERT_TRUE(tree.getChain("ur5e_base_link", kUrFrameNames[k], chains[k])) << kUrFrameNames[k];
    fk.push_back(std::make_unique<KDL::ChainFkSolverPos_recursive>(chains[k]));
    jac.push_back(std::make_unique<KDL::ChainJntToJacSolver>(chains[k]));
  }
  ASSERT_EQ(chains[7].getNrOfJoints(), 6u);

  std::mt19937 rng(5);
  Matrix6Xd J(6, 6);
  double worst_fk = 0, worst_jac = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = trial == 0 ? Ur5eHome() : RandomQ(m, rng);
    ForwardKinematics(m, d, q);
    for (int k = 1; k < 8; ++k) {
      const int nj = static_cast<int>(chains[k].getNrOfJoints());
      KDL::JntArray qk(nj);
      qk.data = q.head(nj);
      KDL::Frame F;
      ASSERT_GE(fk[k - 1]->JntToCart(qk, F), 0);
      const int f = m.FrameIndex(kUrFrameNames[k]);
      const Pose& X = d.X_WF[f];
      for (int r = 0; r < 3; ++r) {
        worst_fk = std::max(worst_fk, std::abs(F.p(r) - X.translation()[r]));
        for (int c = 0; c < 3; ++c) worst_fk = std::max(worst_fk, std::abs(F.M(r, c) - X.rotation()(r, c)));
      }
      KDL::Jacobian Jk(nj);
      ASSERT_GE(jac[k - 1]->JntToJac(qk, Jk), 0);
      FrameJacobian(m, d, f, J);
      worst_jac = std::max(worst_jac, (J.leftCols(nj) - Jk.data).cwiseAbs().maxCoeff());
      if (nj < 6) worst_jac = std::max(worst_jac, J.rightCols(6 - nj).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst_fk, 1e-10);
  EXPECT_LT(worst_jac, 1e-10);
  std::cout << "UR5e vs KDL (100 configurations, 7 frames): FK " << worst_fk << ", Jacobians " << worst_jac << "\n";
}

// A hand-built chain with a prismatic joint, a tilted axis and fixed frames
// (the code paths the FR3 does not exercise), against finite differences.
TEST(ChainModel, PrismaticAndTiltedAxesMatchCentralDifferences) {
  ChainModel m("root");
  const Pose X1(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0, 1).normalized()).toRotationMatrix());
  ChainJoint j1{"slide", JointType::kPrismatic, Eigen::Vector3d(1, 2, 2), {}, -1};
  const int f1 = m.AddJointFrame("carriage", 0, X1, j1);
  const int f1b = m.AddFixedFrame("bracket", f1, Pose(Eigen::Vector3d(0, 0.1, 0), Eigen::Matrix3d::Identity()));
  ChainJoint j2{"turn", JointType::kRevolute, Eigen::Vector3d(0.3, -0.5, 0.8), {}, -1};
  const int f2 = m.AddJointFrame("arm", f1b, Pose(Eigen::Vector3d(0.2, 0, 0), Eigen::Matrix3d::Identity()), j2);
  const int tip = m.AddFixedFrame("tip", f2, Pose(Eigen::Vector3d(0.5, 0.1, -0.2), ExpSO3(Eigen::Vector3d(0.3, 0.2, 0.1))));
  EXPECT_NEAR(m.joint(0).axis.norm(), 1.0, 1e-15);
  EXPECT_EQ(m.frame(f1b).num_supporting, 1);
  ChainData d(m), dp(m), dm(m);
  Eigen::VectorXd q(2);
  q << 0.37, -1.1;
  ForwardKinematics(m, d, q);
  // The prismatic joint moves along its world axis.
  EXPECT_LT((d.X_WF[f1].translation() - (X1.translation() + X1.rotation() * m.joint(0).axis * 0.37)).norm(), 1e-15);
  Matrix6Xd J(6, 2), Jfd(6, 2);
  for (int frame : {f1, f1b, f2, tip}) {
    FrameJacobian(m, d, frame, J);
    for (int k = 0; k < 2; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += 1e-6;
      qm[k] -= 1e-6;
      ForwardKinematics(m, dp, qp);
      ForwardKinematics(m, dm, qm);
      const Eigen::Matrix3d& R = d.X_WF[frame].rotation();
      Jfd.col(k).head<3>() = (dp.X_WF[frame].translation() - dm.X_WF[frame].translation()) / 2e-6;
      Jfd.col(k).tail<3>() = (LogSO3(dp.X_WF[frame].rotation() * R.transpose()) - LogSO3(dm.X_WF[frame].rotation() * R.transpose())) / 2e-6;
    }
    EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-8) << m.frame(frame).name;
  }
  // A point attached to a frame: J_v' = J_v - [r]x J_w.
  const Eigen::Vector3d p = d.X_WF[tip].ToWorld(Eigen::Vector3d(0.1, -0.3, 0.2));
  Matrix6Xd Jp(6, 2);
  PointJacobian(m, d, tip, p, Jp);
  FrameJacobian(m, d, tip, J);
  const Eigen::Vector3d r = p - d.X_WF[tip].translation();
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT((Jp.col(k).head<3>() - (J.col(k).head<3>() + J.col(k).tail<3>().cross(r))).norm(), 1e-15);
  }
}

// Joints about +-z take a fast path; it must agree with the general
// (Rodrigues) one, reached here through an axis a hair off z.
TEST(ChainModel, AxisZFastPathMatchesTheGeneralRotation) {
  for (double sign : {1.0, -1.0}) {
    ChainModel fast("b"), general("b");
    const Pose X(Eigen::Vector3d(0.1, 0, 0.2), ExpSO3(Eigen::Vector3d(0.5, -0.3, 0.2)));
    fast.AddJointFrame("l", 0, X, ChainJoint{"j", JointType::kRevolute, Eigen::Vector3d(0, 0, sign), {}, -1});
    general.AddJointFrame("l", 0, X, ChainJoint{"j", JointType::kRevolute, Eigen::Vector3d(1e-20, 0, sign), {}, -1});
    ChainData df(fast), dg(general);
    for (double q : {0.0, 0.3, -2.1, 3.0}) {
      ForwardKinematics(fast, df, Eigen::VectorXd::Constant(1, q));
      ForwardKinematics(general, dg, Eigen::VectorXd::Constant(1, q));
      EXPECT_LT((df.X_WF[1].rotation() - dg.X_WF[1].rotation()).cwiseAbs().maxCoeff(), 1e-15) << sign << " " << q;
      EXPECT_LT((df.X_WF[1].rotation() - X.rotation() * Eigen::AngleAxisd(sign * q, Eigen::Vector3d::UnitZ()).toRotationMatrix())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-15);
    }
  }
}

// ------------------------------------------------------------------ input validation

TEST(ChainModel, RejectsBadInput) {
  const RobotModel robot = Fr3Robot();
  RobotData d(robot);
  Eigen::VectorXd q = Qbar();
  EXPECT_EQ(ErrorOf([&] { ForwardKinematics(robot, d, q.head(6)); }), "q must have 7 entries (one per joint), got 6");
  q[2] = std::nan("");
  EXPECT_EQ(ErrorOf([&] { ForwardKinematics(robot, d, q); }), "q[2] (joint \"fr3_joint3\") must be finite, got nan");
  q[2] = INFINITY;
  EXPECT_EQ(ErrorOf([&] { ForwardKinematics(robot.chain, d.chain, q); }),
            "q[2] (joint \"fr3_joint3\") must be finite, got inf");
  EXPECT_THROW(ForwardKinematics(robot, d, q), std::invalid_argument);
  ForwardKinematics(robot, d, Qbar());
  Matrix6Xd J(6, 7), J6(6, 6);
  EXPECT_EQ(ErrorOf([&] { PrimitiveJacobian(robot, d, 7, J); }), "primitive must be in [0, 7), got 7");
  EXPECT_EQ(ErrorOf([&] { PrimitiveJacobian(robot, d, 0, J6); }), "J must have 7 columns (one per joint), got 6");
  EXPECT_EQ(ErrorOf([&] { FrameJacobian(robot.chain, d.chain, -1, J); }), "frame must be in [0, 11), got -1");
  const ChainModel other("x");
  ChainData small(other);
  EXPECT_NE(ErrorOf([&] { ForwardKinematics(robot.chain, small, Qbar()); }).find("data was made for a different model"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { (void)robot.chain.FrameIndex("fr3_link9"); })
                .find("frame \"fr3_link9\" is not in the chain (frames: fr3_link0, fr3_link1"),
            std::string::npos);

  ChainModel m("base");
  ChainJoint j{"j", JointType::kRevolute, Eigen::Vector3d::Zero(), {}, -1};
  EXPECT_NE(ErrorOf([&] { m.AddJointFrame("a", 0, Pose(), j); }).find("axis must be finite and non-zero"),
            std::string::npos);
  j.axis = Eigen::Vector3d::UnitZ();
  j.limits.q_min = 1, j.limits.q_max = 0;
  EXPECT_NE(ErrorOf([&] { m.AddJointFrame("a", 0, Pose(), j); }).find("q_min <= q_max, got q_min = 1, q_max = 0"),
            std::string::npos);
  j.limits = {};
  j.limits.v_max = 0;
  EXPECT_NE(ErrorOf([&] { m.AddJointFrame("a", 0, Pose(), j); }).find("limits.v_max must be > 0, got 0"),
            std::string::npos);
  j.limits = {};
  Pose skew;
  skew.rotation()(0, 1) = 0.1;
  EXPECT_NE(ErrorOf([&] { m.AddJointFrame("a", 0, skew, j); }).find("X_PJ must be a rotation"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.AddFixedFrame("base", 0, Pose()); }).find("frame \"base\" already exists"),
            std::string::npos);
  // Two joints hanging off the base: not a chain.
  m.AddJointFrame("a", 0, Pose(), j);
  j.name = "k";
  EXPECT_NE(ErrorOf([&] { m.AddJointFrame("b", 0, Pose(), j); }).find("the joints must form a single chain"),
            std::string::npos);
  m.AddJointFrame("b", 1, Pose(), j);
  EXPECT_NE(ErrorOf([&] { m.AddJointFrame("c", 2, Pose(), j); }).find("joint \"k\" already exists"), std::string::npos);
}

// ------------------------------------------------------------------ URDF loader errors

// Replaces the first occurrence of `from` in the FR3 URDF.
std::string EditedUrdf(const std::string& from, const std::string& to) {
  std::string s = ReadFile(kUrdf);
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(UrdfLoader, Errors) {
  const std::string urdf = ReadFile(kUrdf);
  EXPECT_NE(ErrorOf([&] { io::ChainFromUrdfString(urdf, "fr3_link0", "fr3_link9", "fr3.urdf"); })
                .find("fr3.urdf: tip_link \"fr3_link9\" is not a link of robot \"fr3\" (links: fr3_hand, "),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { io::ChainFromUrdfString(urdf, "base", "fr3_hand", "fr3.urdf"); })
                .find("fr3.urdf: base_link \"base\" is not a link"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { io::ChainFromUrdfString(urdf, "fr3_link5", "fr3_link3", "fr3.urdf"); }),
            "fr3.urdf: tip_link \"fr3_link3\" is not below base_link \"fr3_link5\" (walking up from the tip reached the "
            "root \"fr3_link0\")");
  EXPECT_EQ(ErrorOf([&] { io::ChainFromUrdfFile("/nonexistent/robot.urdf", "a", "b"); }),
            "/nonexistent/robot.urdf: cannot open the file");
  const std::string bad_xml = ErrorOf([&] { io::ChainFromUrdfString("<robot name=\"r\"><link name=\"a\">", "a", "", "bad.urdf"); });
  EXPECT_EQ(bad_xml.rfind("bad.urdf: not a valid URDF: ", 0), 0u) << bad_xml;
  const std::string dangling =
      ErrorOf([&] { io::ChainFromUrdfString(EditedUrdf("<parent link=\"fr3_link3\"/>", "<parent link=\"fr3_link33\"/>"),
                                        "fr3_link0", "fr3_hand", "e.urdf"); });
  EXPECT_NE(dangling.find("e.urdf: not a valid URDF: "), std::string::npos) << dangling;
  EXPECT_NE(dangling.find("fr3_link33"), std::string::npos) << dangling;

  // A branch at link 4: fine with a tip (the branch is off the path), an
  // error without one.
  const std::string branched = EditedUrdf("<link name=\"fr3_link8\"/>",
                                          "<link name=\"fr3_link8\"/>\n<joint name=\"camera_joint\" type=\"fixed\">"
                                          "<parent link=\"fr3_link4\"/><child link=\"camera\"/></joint>"
                                          "<link name=\"camera\"/>");
  EXPECT_EQ(io::ChainFromUrdfString(branched, "fr3_link0", "fr3_hand").nq(), 7);
  EXPECT_EQ(ErrorOf([&] { io::ChainFromUrdfString(branched, "fr3_link0", "", "b.urdf"); }),
            "b.urdf: link \"fr3_link4\" has 2 child joints (camera_joint, fr3_joint5): not a serial chain from "
            "base_link \"fr3_link0\"; name a tip_link");
  // Without a tip the unbranched FR3 is followed to its leaf.
  EXPECT_EQ(io::ChainFromUrdfString(urdf, "fr3_link0", "").frames().back().name, "fr3_hand_tcp");
  // A sub-chain from an inner link.
  const ChainModel wrist = io::ChainFromUrdfString(urdf, "fr3_link4", "fr3_link8");
  EXPECT_EQ(wrist.nq(), 3);
  EXPECT_EQ(wrist.joint(0).name, "fr3_joint5");

  EXPECT_EQ(ErrorOf([&] {
              io::ChainFromUrdfString(EditedUrdf("<joint name=\"fr3_joint3\" type=\"revolute\">",
                                             "<joint name=\"fr3_joint3\" type=\"floating\">"),
                                  "fr3_link0", "fr3_hand", "f.urdf");
            }),
            "f.urdf: joint \"fr3_joint3\" is of type floating; a chain joint must be revolute, continuous, prismatic or "
            "fixed");
  EXPECT_EQ(ErrorOf([&] {
              io::ChainFromUrdfString(EditedUrdf("<limit lower=\"-2.4937\" upper=\"2.4937\" velocity=\"1.5\" effort=\"87\"/>",
                                             "<limit lower=\"-2.4937\" upper=\"2.4937\" velocity=\"1.5\" effort=\"87\"/>"
                                             "<mimic joint=\"fr3_joint2\"/>"),
                                  "fr3_link0", "fr3_hand", "m.urdf");
            }),
            "m.urdf: joint \"fr3_joint3\" is a mimic joint (not supported on the chain)");
  EXPECT_EQ(ErrorOf([&] {
              io::ChainFromUrdfString(EditedUrdf("velocity=\"1.5\" effort=\"87\"", "velocity=\"0\" effort=\"87\""),
                                  "fr3_link0", "fr3_hand", "v.urdf");
            }),
            "v.urdf: joint \"fr3_joint3\" (frame \"fr3_link3\"): limits.v_max must be > 0, got 0");
  // Continuous joints are revolute without position limits.
  const ChainModel cont = io::ChainFromUrdfString(
      EditedUrdf("<joint name=\"fr3_joint7\" type=\"revolute\">", "<joint name=\"fr3_joint7\" type=\"continuous\">"),
      "fr3_link0", "fr3_hand");
  EXPECT_EQ(cont.joint(6).type, JointType::kRevolute);
  EXPECT_TRUE(std::isinf(cont.joint(6).limits.q_max));
  EXPECT_EQ(cont.joint(6).limits.v_max, 3.0);
}

}  // namespace
}  // namespace tvcbf
