// Scenario files: YAML typing, --set overrides, strict parsing with errors
// that name the file, the field and the value; every shipped scenario loads.
#include "tvcbf/io/scenario_file.h"

#include <filesystem>
#include <functional>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/estimation/pose_ekf.h"

#include "tvcbf/barrier/barrier.h"
#include "tvcbf/baselines/mpc.h"
#include "tvcbf/io/shape_json.h"
#include "tvcbf/qp/dense_qp.h"
#include "tvcbf/sim/motion.h"

namespace tvcbf::io {
namespace {

constexpr const char* kMinimal = R"(
name: t
duration: 1.0
robot:
  start: [0, 0, 0]
  primitives:
    - {type: sphere, radius: 0.5}
obstacles:
  - name: box
    primitives:
      - {type: box, size: [3, 0.4, 2]}
    motion: {type: constant_velocity, position: [5, 0, 0], velocity: [-4, 0, 0]}
controller: {type: tvcbf, k: 1, b: 1}
)";

sim::Scenario Parse(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  nlohmann::json doc = ParseYamlText(yaml, "test.yaml");
  for (const auto& s : sets) ApplyOverride(doc, s);
  return ParseScenario(doc);
}

std::string ErrorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    const sim::Scenario s = Parse(yaml, sets);
    sim::Validate(s);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// The message of the ScenarioError that f() throws (a note saying there was
// none if it returns).
template <class F>
std::string ScenarioErrorOf(F&& f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no ScenarioError thrown)";
}

std::string LoadError(const std::string& path) {
  return ScenarioErrorOf([&] { LoadScenario(path, {}); });
}

// The error of parsing text as the YAML file `name`.
std::string ErrorOfText(const std::string& text, const std::string& name = "wide.yaml") {
  return ScenarioErrorOf([&] { ParseYamlText(text, name); });
}

TEST(ScenarioFile, ParsesTheMinimalFile) {
  const sim::Scenario s = Parse(kMinimal);
  EXPECT_EQ(s.name, "t");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].motion.velocity, Eigen::Vector3d(-4, 0, 0));
  EXPECT_EQ(s.controller.params.k, 1.0);
  EXPECT_EQ(s.controller.params.beta, 1.03);  // default
  EXPECT_EQ(s.robot.shapes[0].type(), ShapeType::kSphere);
}

// One set of estimator defaults: a file without an estimator section gets the
// values CvKalmanSettings and PoseEkfSettings start from (estimation/defaults.h).
TEST(ScenarioFile, EstimatorDefaultsAreTheLibrarys) {
  const sim::Scenario s = Parse(kMinimal);
  const CvKalmanSettings kf;
  const PoseEkfSettings ekf;
  EXPECT_EQ(s.estimator.process_noise, kf.process_noise_density(0, 0));
  EXPECT_EQ(s.estimator.initial_velocity_std, kf.initial_velocity_std);
  EXPECT_EQ(s.estimator.process_noise, ekf.acceleration_noise_density(0, 0));
  EXPECT_EQ(s.estimator.angular_process_noise, ekf.angular_acceleration_noise_density(0, 0));
  EXPECT_EQ(s.estimator.initial_velocity_std, ekf.initial_velocity_std);
  EXPECT_EQ(s.estimator.initial_angular_velocity_std, ekf.initial_angular_velocity_std);
  EXPECT_TRUE(kf.process_noise_density.isDiagonal());
}

TEST(ScenarioFile, OverridesByPath) {
  const sim::Scenario s = Parse(kMinimal, {"obstacles.0.motion.velocity=[-6,0,0]", "controller.k=2",
                                           "controller.dhdt=static", "robot.u_min=[-.inf, -1]", "seed=42",
                                           "robot.primitives.0.radius=0.25"});
  EXPECT_EQ(s.obstacles[0].motion.velocity, Eigen::Vector3d(-6, 0, 0));
  EXPECT_EQ(s.controller.params.k, 2.0);
  EXPECT_EQ(s.controller.dhdt, DhDtMode::kStatic);
  EXPECT_EQ(s.controller.class_k, ClassKMode::kLinear);  // defaults (docs/spinning.md)
  EXPECT_EQ(s.controller.rotation, RotationMode::kFull);
  const sim::Scenario ff = Parse(kMinimal, {"controller.class_k=log", "controller.rotation=clearance", "controller.gamma2=0.25"});
  EXPECT_EQ(ff.controller.class_k, ClassKMode::kLog);
  EXPECT_EQ(ff.controller.rotation, RotationMode::kClearance);
  EXPECT_EQ(ff.controller.params.gamma2, 0.25);
  EXPECT_TRUE(std::isinf(s.robot.u_min[0]) && s.robot.u_min[0] < 0);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.robot.shapes[0].radius(), 0.25);
  // A new key in an existing mapping, and appending to a list.
  const sim::Scenario t = Parse(kMinimal, {"controller.gamma=0.5", "obstacles.1={name: b, primitives: [{type: sphere, radius: 1}], motion: {position: [0, 5, 0]}}"});
  EXPECT_EQ(t.controller.params.gamma, 0.5);
  ASSERT_EQ(t.obstacles.size(), 2u);
  EXPECT_EQ(t.obstacles[1].motion.p0, Eigen::Vector3d(0, 5, 0));
  // Quoted values stay strings (and are then rejected where a number is expected).
  EXPECT_NE(ErrorOf(kMinimal, {"controller.k='2'"}).find("controller.k must be a number, got \"2\""), std::string::npos)
      << ErrorOf(kMinimal, {"controller.k='2'"});
}

// controller.danger by name, including the pose modes; an unknown name is
// rejected with the value and the allowed names.
TEST(ScenarioFile, DangerModesParseByName) {
  EXPECT_EQ(Parse(kMinimal).controller.danger, DangerMode::kPaper);  // default
  EXPECT_EQ(Parse(kMinimal, {"controller.danger=exact"}).controller.danger, DangerMode::kExact);
  EXPECT_EQ(Parse(kMinimal, {"controller.danger=pose"}).controller.danger, DangerMode::kPose);
  EXPECT_EQ(Parse(kMinimal, {"controller.danger=pose_exact"}).controller.danger, DangerMode::kPoseExact);
  const std::string e = ErrorOf(kMinimal, {"controller.danger=poses"});
  EXPECT_NE(e.find("controller.danger must be one of paper, exact, pose, pose_exact; got \"poses\""), std::string::npos) << e;
}

TEST(ScenarioFile, BadOverridesAreNamed) {
  EXPECT_NE(ErrorOf(kMinimal, {"controller"}).find("expected path=value"), std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal, {"nope.k=1"}).find("scenario has unknown key \"nope\""), std::string::npos)
      << ErrorOf(kMinimal, {"nope.k=1"});
  EXPECT_NE(ErrorOf(kMinimal, {"name.x=1"}).find("name is not a mapping or a list"), std::string::npos)
      << ErrorOf(kMinimal, {"name.x=1"});
  EXPECT_NE(ErrorOf(kMinimal, {"obstacles.5.name=x"}).find("index 5 is out of range (the list has 1 entries)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal, {"obstacles.x.name=y"}).find("must be an array index"), std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal, {"controller.k=[1"}).find("YAML syntax error"), std::string::npos);
}

// Each malformed document and the field its error must name (with the value):
// the --set overrides of a case and the text its error must contain, a table
// in malformed_overrides.json next to this file.
TEST(ScenarioFile, MalformedFilesNameTheFieldAndValue) {
  const std::string table = std::string(TVCBF_SOURCE_DIR) + "/src/tvcbf/io/test/malformed_overrides.json";
  std::ifstream in(table);
  ASSERT_TRUE(in) << "cannot open " << table;
  const nlohmann::json cases = nlohmann::json::parse(in).at("cases");
  ASSERT_EQ(cases.size(), 31u) << table;  // every case is read
  for (const nlohmann::json& c : cases) {
    const auto sets = c.at("set").get<std::vector<std::string>>();
    const auto expected = c.at("error").get<std::string>();
    const std::string err = ErrorOf(kMinimal, sets);
    EXPECT_NE(err.find(expected), std::string::npos) << "--set " << sets[0] << "\n  got:      " << err
                                                     << "\n  expected: " << expected;
  }
}

TEST(ScenarioFile, FileErrorsStartWithTheFileName) {
  const auto dir = std::filesystem::temp_directory_path() / "tvcbf_scenario_file_test";
  std::filesystem::create_directories(dir);
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "name: x\nrobot: [1, 2\n";
  const std::string syntax = LoadError(bad);
  EXPECT_EQ(syntax.rfind(bad + ": YAML syntax error at line", 0), 0u) << syntax;
  const std::string dup = (dir / "dup.yaml").string();
  std::ofstream(dup) << "name: x\nname: y\n";
  EXPECT_THROW(LoadScenario(dup, {}), ScenarioError);
  EXPECT_NE(LoadError((dir / "missing.yaml").string()).find("cannot open the file"), std::string::npos);
  const std::string field = (dir / "field.yaml").string();
  std::ofstream(field) << kMinimal << "dt: 0\n";
  EXPECT_EQ(LoadError(field), field + ": dt must be finite and > 0, got 0");
  // A directory is a read error, not an empty document.
  EXPECT_EQ(LoadError(dir.string()), dir.string() + ": cannot read the file: it is a directory");
}

// A quaternion is normalised by its largest |entry| first: [1e200, 1e200, 0, 0]
// (whose plain norm overflows to inf) is [1, 1, 0, 0], not the identity.
TEST(ScenarioFile, HugeQuaternionsAreNormalisedNotLost) {
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto primitive = [](const std::string& q) {
    return Parse(kMinimal, {"obstacles.0.primitives.0.quaternion=" + q}).obstacles[0].X_OP[0].rotation();
  };
  const auto motion = [](const std::string& q) {
    const sim::Scenario s = Parse(kMinimal, {"obstacles.0.motion.quaternion=" + q});
    sim::Validate(s);
    return sim::Evaluate(s.obstacles[0].motion, 0.0).X_WO.rotation();
  };
  for (const std::string q : {"[1, 1, 0, 0]", "[1e200, 1e200, 0, 0]", "[1.7e308, 1.7e308, 0, 0]", "[1e-10, 1e-10, 0, 0]"}) {
    SCOPED_TRACE(q);
    EXPECT_TRUE(primitive(q).isApprox(expected, 1e-15)) << primitive(q);
    EXPECT_TRUE(motion(q).isApprox(expected, 1e-15)) << motion(q);
  }
  // The JSON pose reader (tvcbf scaling, robot files) shares the normalisation.
  const Pose X = ParsePose(nlohmann::json{{"position", {0, 0, 0}}, {"quaternion", {1e200, 1e200, 0, 0}}}, "a");
  EXPECT_TRUE(X.rotation().isApprox(expected, 1e-15)) << X.rotation();
  // Zero stays an error, however it is written.
  EXPECT_NE(ErrorOf(kMinimal, {"obstacles.0.primitives.0.quaternion=[0, 0, 0, 0]"})
                .find("obstacles.0.primitives.0.quaternion must be finite and non-zero, got [0,0,0,0]"),
            std::string::npos);
}

TEST(ScenarioFile, OneYamlDocumentPerFile) {
  EXPECT_EQ(ErrorOfText(std::string(kMinimal) + "---\nname: second\n", "two.yaml"),
            "two.yaml: must hold one YAML document, got more than one");
  // A document start marker on its own is still one document.
  EXPECT_EQ(Parse(std::string("---\n") + kMinimal).name, "t");
  // An empty file holds no document: it reads as null (rejected later, as not a mapping).
  EXPECT_TRUE(ParseYamlText("", "empty.yaml").is_null());
  // A lone comma made yaml-cpp 0.7's LoadAll produce empty documents until
  // memory ran out (found by fuzz_scenario_loader); now it is an error.
  EXPECT_EQ(ErrorOfText(","), "wide.yaml: YAML syntax error: not a valid YAML document");
}

TEST(ScenarioFile, AliasBombIsBounded) {
  // 10 levels of 10 aliases: 10^10 nodes when expanded (found by fuzz_scenario_loader).
  std::string text = "a0: &a0 [1,1,1,1,1,1,1,1,1,1]\n";
  for (int i = 1; i < 10; ++i) {
    const std::string p = "*a" + std::to_string(i - 1);
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [" + p;
    for (int j = 1; j < 10; ++j) text += "," + p;
    text += "]\n";
  }
  EXPECT_EQ(ErrorOfText(text, "bomb.yaml"), "bomb.yaml: expands to more than 1000000 nodes (YAML aliases?)");
  // A long scalar aliased many times: few nodes, many bytes.
  std::string wide = "s: &s " + std::string(1 << 20, 'x') + "\nl: [";
  for (int i = 0; i < 100; ++i) wide += std::string(i ? "," : "") + "*s";
  wide += "]\n";
  EXPECT_EQ(ErrorOfText(wide), "wide.yaml: expands to more than 67108864 bytes of text (YAML aliases?)");
  // Aliases within the budget are expanded.
  const nlohmann::json j = ParseYamlText("a: &x [1, 2]\nb: *x\n", "ok.yaml");
  EXPECT_EQ(j["b"], nlohmann::json::array({1, 2}));
}

TEST(ScenarioFile, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(TVCBF_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    const sim::Scenario s = LoadScenario(entry.path().string(), {});
    EXPECT_EQ(s.name, entry.path().stem().string());  // the name matches the file
    ++n;
  }
  EXPECT_GE(n, 12);
}


// One way to check inputs: every module rejects a bad value with an error
// derived from InputError, and prints the same value the same way.
TEST(InputErrors, OneBaseClassAndOneNumberFormatAcrossModules) {
  const std::vector<std::pair<std::string, std::function<void()>>> cases = {
      {"geometry", [] { Shape::Sphere(-0.1); }},
      {"barrier", [] {
         BarrierParams p;
         p.gamma = -0.1;
         Validate(p, "controller");
       }},
      {"estimation", [] {
         CvKalmanSettings k;
         k.initial_velocity_std = -0.1;
         CvKalmanFilter f(k);
       }},
      {"qp", [] {
         QpSettings q;
         q.tolerance = -0.1;
         DenseQp qp(2, 0, q);
       }},
      {"baselines", [] {
         baselines::MpcSettings m;
         m.d_risk = -0.1;
         baselines::Validate(m);
       }},
      {"sim", [] {
         sim::Scenario sc = Parse(kMinimal);
         sc.dt = -0.1;
         sim::Validate(sc);
       }},
      {"io (shape JSON)", [] { ParseShape(nlohmann::json{{"type", "sphere"}, {"radius", -0.1}}, "s"); }},
      {"io (scenario file)", [] { Parse(kMinimal, {"robot.primitives.0.radius=-0.1"}); }},
  };
  for (const auto& [module, f] : cases) {
    try {
      f();
      ADD_FAILURE() << module << ": no error";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("got -0.1"), std::string::npos) << module << ": " << what;
      EXPECT_EQ(what.find("0.10000000000000001"), std::string::npos) << module << ": " << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << module << ": not an InputError: " << e.what();
    }
  }
}

}  // namespace
}  // namespace tvcbf::io
