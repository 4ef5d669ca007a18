// Robot files: the shipped FR3 collision model loads as the authors' table
// says, and bad files fail with messages naming the file, field and value.
#include "tvcbf/io/robot_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tvcbf/io/scenario_file.h"

namespace tvcbf::io {
namespace {

const std::string kModels = std::string(TVCBF_SOURCE_DIR) + "/models/fr3";
const std::string kFile = kModels + "/collision.yaml";

// Parses `yaml` as if it were a file in models/fr3 (so "urdf: fr3.urdf" resolves).
RobotModel Parse(const std::string& yaml) { return ParseRobotFile(ParseYamlText(yaml, "r.yaml"), kModels + "/r.yaml"); }

std::string ErrorOf(const std::string& yaml) {
  try {
    Parse(yaml);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kHead = "urdf: fr3.urdf\nbase_link: fr3_link0\ntip_link: fr3_hand\n";

TEST(RobotFile, LoadsTheFr3CollisionModel) {
  const RobotModel robot = LoadRobotFile(kFile);
  EXPECT_EQ(robot.chain.nq(), 7);
  EXPECT_EQ(robot.chain.frames().back().name, "fr3_hand_tcp");
  ASSERT_EQ(robot.num_primitives(), 7);
  const char* links[7] = {"fr3_link3", "fr3_link4", "fr3_link5", "fr3_link5", "fr3_link6", "fr3_link7", "fr3_hand"};
  const double radius[7] = {0.09, 0.09, 0.09, 0.055, 0.08, 0.07, 0.12};
  const double length[7] = {0.15, 0.12, 0.10, 0.14, 0.06, 0.14, 0};
  const Eigen::Vector3d offset[7] = {{0, 0, -0.145}, {0, 0, 0}, {0, 0, -0.26}, {0, 0.08, -0.13},
                                     {0, 0, -0.03},  {0, 0, 0.01}, {0, 0, 0.04}};
  for (int i = 0; i < 7; ++i) {
    const PrimitiveAttachment& a = robot.attachments[static_cast<size_t>(i)];
    const Shape& s = robot.shapes[static_cast<size_t>(i)];
    EXPECT_EQ(robot.chain.frame(a.frame).name, links[i]) << i;
    EXPECT_EQ(s.type(), i < 6 ? ShapeType::kCapsule : ShapeType::kSphere) << i;
    EXPECT_EQ(s.radius(), radius[i]) << i;
    EXPECT_EQ(s.length(), length[i]) << i;
    EXPECT_EQ(a.X_LP.translation(), offset[i]) << i;
    // A capsule's body x (its segment) is the link's z axis.
    if (i < 6) {
      EXPECT_LT((a.X_LP.rotation().col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-15) << i;
    }
  }
  EXPECT_EQ(robot.attachments[6].name, "hand");
  EXPECT_EQ(robot.chain.base_pose().translation(), Eigen::Vector3d::Zero());
}

// A URDF given where a robot YAML is expected: an error that says so (not a YAML syntax error),
// by extension and by content (a URDF copied to a .yaml name).
TEST(RobotFile, UrdfGivenForARobotFileSaysSo) {
  const std::string urdf = kModels + "/fr3.urdf";
  try {
    LoadRobotFile(urdf);
    FAIL();
  } catch (const RobotFileError& e) {
    EXPECT_NE(std::string(e.what()).find("this is a URDF"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("LoadUrdfRobot"), std::string::npos) << e.what();
  }
  const std::string copy = ::testing::TempDir() + "/fr3_copy.yaml";
  {
    std::ifstream in(urdf);
    std::ofstream out(copy);
    out << "\n  " << in.rdbuf();
  }
  try {
    LoadRobotFile(copy);
    FAIL();
  } catch (const RobotFileError& e) {
    EXPECT_NE(std::string(e.what()).find("this is a URDF"), std::string::npos) << e.what();
  }
}

TEST(RobotFile, BasePose) {
  const RobotModel robot = Parse(std::string(kHead) +
                                 "base_pose: {position: [0.1, 0, 0.7], quaternion: [0, 0, 0, 1]}\n"
                                 "primitives: []\n");
  EXPECT_EQ(robot.chain.base_pose().translation(), Eigen::Vector3d(0.1, 0, 0.7));
  EXPECT_LT((robot.chain.base_pose().rotation() - Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(), 1e-15);
}

TEST(RobotFile, ErrorsNameFileFieldAndValue) {
  const std::string prims = "primitives:\n  - {link: fr3_link3, type: capsule, radius: 0.09, length: 0.15, position: [0, 0, 0]}\n";
  EXPECT_EQ(ErrorOf(std::string(kHead) + "primitives:\n  - {link: fr3_link3, type: sphere, radius: 1}\n"
                                         "  - {link: fr3_link3, type: capsule, radius: -1, length: 0.1}\n"),
            kModels + "/r.yaml: primitives.1.radius must be finite and > 0, got -1");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "primitives:\n  - {link: fr3_link9, type: sphere, radius: 1}\n"),
            kModels + "/r.yaml: primitives.0.link \"fr3_link9\" is not in the chain fr3_link0 -> fr3_hand (links: "
                      "fr3_link0, fr3_link1, fr3_link2, fr3_link3, fr3_link4, fr3_link5, fr3_link6, fr3_link7, fr3_link8, "
                      "fr3_hand)");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "primitives:\n  - {type: sphere, radius: 1}\n"),
            kModels + "/r.yaml: primitives.0.link is required");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "primitives:\n  - {link: fr3_hand, type: sphere, radius: 1, offset: [0, 0, 1]}\n")
                .find(kModels + "/r.yaml: primitives.0 has unknown key \"offset\""),
            0u);
  EXPECT_EQ(ErrorOf(std::string(kHead) +
                    "primitives:\n  - {link: fr3_hand, type: sphere, radius: 1, quaternion: [0, 0, 0, 0]}\n"),
            kModels + "/r.yaml: primitives.0.quaternion must be finite and non-zero, got [0,0,0,0]");
  EXPECT_EQ(ErrorOf("urdf: fr3.urdf\nbase_link: fr3_link0\n" + prims), kModels + "/r.yaml: tip_link is required");
  EXPECT_EQ(ErrorOf("urdf: fr3.urdf\nbase_link: fr3_link0\ntip_link: 3\n" + prims),
            kModels + "/r.yaml: tip_link must be a non-empty string, got 3");
  EXPECT_EQ(ErrorOf(std::string(kHead) + "limbs: 3\n" + prims).find(kModels + "/r.yaml: robot file has unknown key \"limbs\""), 0u);
  EXPECT_EQ(ErrorOf(std::string(kHead) + "primitives: 3\n"), kModels + "/r.yaml: primitives must be a list, got 3");
  // URDF problems keep the URDF loader's message (it names the URDF file).
  EXPECT_EQ(ErrorOf("urdf: fr3.urdf\nbase_link: fr3_link0\ntip_link: fr3_link9\n" + prims)
                .find(kModels + "/r.yaml: " + kModels + "/fr3.urdf: tip_link \"fr3_link9\" is not a link"),
            0u);
  EXPECT_EQ(ErrorOf("urdf: nope.urdf\nbase_link: fr3_link0\ntip_link: fr3_hand\n" + prims),
            kModels + "/r.yaml: " + kModels + "/nope.urdf: cannot open the file");
  // The YAML layer: missing file, syntax errors.
  try {
    LoadRobotFile(kModels + "/missing.yaml");
    ADD_FAILURE();
  } catch (const RobotFileError& e) {
    EXPECT_EQ(std::string(e.what()), kModels + "/missing.yaml: cannot open the file");
  }
}

}  // namespace
}  // namespace tvcbf::io
