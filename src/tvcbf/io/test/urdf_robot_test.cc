// Robots from URDF <collision> elements (io/urdf_robot.h) and collision
// meshes (io/mesh_file.h): every geometry type, capsule fusion (checked with
// FCL distances against the three original primitives), mesh formats (STL
// ASCII / binary, OBJ, DAE with its unit), scale, package:// resolution, and
// a corpus of malformed URDFs with the exact message each gives.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "fcl_oracle.h"
#include "tvcbf/io/mesh_file.h"
#include "tvcbf/io/robot_file.h"
#include "tvcbf/io/urdf_robot.h"

namespace tvcbf::io {
namespace {

namespace fs = std::filesystem;

const std::string kMeshes = std::string(TVCBF_SOURCE_DIR) + "/tests/meshes";

// A two-joint arm; LINK1 and LINK2 are the links' inner XML (collisions).
std::string Arm(const std::string& link1, const std::string& link2 = "") {
  return R"(<robot name="toy">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/></joint>
  <link name="l1">)" + link1 + R"(</link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/></joint>
  <link name="l2">)" + link2 + R"(</link>
</robot>)";
}

UrdfRobot Parse(const std::string& xml, UrdfRobotOptions o = {}, const std::string& dir = kMeshes) {
  o.base_link = o.base_link.empty() ? "base" : o.base_link;
  o.tip_link = o.tip_link.empty() ? "l2" : o.tip_link;
  return ParseUrdfRobot(xml, o, "toy.urdf", dir);
}

std::string ErrorOf(const std::string& xml, UrdfRobotOptions o = {}) {
  try {
    Parse(xml, o);
  } catch (const UrdfError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(UrdfRobot, EveryGeometryTypeAtItsOrigin) {
  const UrdfRobot r = Parse(Arm(R"(
    <collision name="ball"><origin xyz="0 0 0.2"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
    <collision name="tube"><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>)",
                                R"(<collision name="pill"><geometry><capsule radius="0.03" length="0.2"/></geometry></collision>
    <collision name="cube"><origin xyz="0 0 1"/><geometry><mesh filename="cube.obj" scale="0.1 0.2 0.3"/></geometry></collision>)"));
  const RobotModel& m = r.model;
  ASSERT_EQ(m.num_primitives(), 5);
  EXPECT_EQ(m.attachments[0].name, "ball");
  EXPECT_EQ(m.shapes[0].type(), ShapeType::kSphere);
  EXPECT_EQ(m.attachments[0].frame, m.chain.FrameIndex("l1"));
  EXPECT_LT((m.attachments[0].X_LP.translation() - Eigen::Vector3d(0, 0, 0.2)).norm(), 1e-15);
  EXPECT_EQ(m.attachments[1].name, "l1_1");  // unnamed: link and index
  EXPECT_EQ(m.shapes[1].type(), ShapeType::kBox);
  // rpy yaw of 90 degrees: body x along link y.
  EXPECT_LT((m.attachments[1].X_LP.rotation().col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_EQ(m.shapes[2].type(), ShapeType::kCylinder);  // a cylinder without end spheres stays one
  // The URDF cylinder's z axis is the tvcbf cylinder's body x.
  EXPECT_LT((m.attachments[2].X_LP.rotation().col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_EQ(m.shapes[3].type(), ShapeType::kCapsule);
  EXPECT_EQ(m.attachments[3].frame, m.chain.FrameIndex("l2"));
  EXPECT_DOUBLE_EQ(m.shapes[3].length(), 0.2);
  // The mesh: the scaled unit cube [0, 0.1] x [0, 0.2] x [0, 0.3] as a 6-face
  // polytope about its centroid.
  EXPECT_EQ(m.shapes[4].type(), ShapeType::kPolytope);
  EXPECT_EQ(m.shapes[4].num_halfspaces(), 6);
  EXPECT_LT((m.attachments[4].X_LP.translation() - Eigen::Vector3d(0.05, 0.1, 1.15)).norm(), 1e-12);
  const Shape box = Shape::Box(Eigen::Vector3d(0.1, 0.2, 0.3));
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.3, -0.1, 0.2), Eigen::Vector3d(-0.02, 0.5, 0.01)}) {
    EXPECT_NEAR(m.shapes[4].Gauge(x), box.Gauge(x), 1e-9);
  }
  EXPECT_EQ(r.sources[4].element, "mesh");
  EXPECT_EQ(r.sources[4].mesh_vertices, 8);
  EXPECT_EQ(r.sources[4].hull_facets, 6);
  EXPECT_FALSE(r.sources[4].approximated);
}

TEST(UrdfRobot, MeshFormatsGiveTheSameCube) {
  const Eigen::Vector3d s(0.5, 2, 1);
  for (const std::string f : {"cube.obj", "cube_ascii.stl"}) {
    const TriangleMesh m = LoadMeshFile(kMeshes + "/" + f, s);
    EXPECT_EQ(m.vertices.size(), 8u) << f;
    EXPECT_EQ(m.triangles.size(), 12u) << f;
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
    for (const auto& v : m.vertices) hi = hi.cwiseMax(v);
    EXPECT_LT((hi - s).norm(), 1e-7) << f;
  }
  // Binary STL written by ToBinaryStl and read back.
  const TriangleMesh cube = LoadMeshFile(kMeshes + "/cube.obj");
  const std::string bytes = ToBinaryStl(cube);
  EXPECT_EQ(bytes.size(), 84u + 50u * 12u);
  const TriangleMesh back = ParseMeshBytes(bytes, "stl", "cube.stl");
  EXPECT_EQ(back.vertices.size(), 8u);
  EXPECT_EQ(back.triangles.size(), 12u);
  // Collada: <unit meter="0.01"> applies; its Z_UP axis is kept (not turned to Y up).
  const TriangleMesh dae = LoadMeshFile(kMeshes + "/cube_cm.dae");
  EXPECT_EQ(dae.vertices.size(), 8u);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1), lo = Eigen::Vector3d::Constant(1);
  for (const auto& v : dae.vertices) {
    hi = hi.cwiseMax(v);
    lo = lo.cwiseMin(v);
  }
  EXPECT_LT((hi - Eigen::Vector3d::Constant(0.01)).norm(), 1e-9) << hi.transpose();
  EXPECT_LT(lo.norm(), 1e-9) << lo.transpose();
}

TEST(UrdfRobot, MeshErrorsNameTheFile) {
  auto error = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const MeshError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error([] { LoadMeshFile(kMeshes + "/nothing.stl"); }), kMeshes + "/nothing.stl: no such file");
  EXPECT_EQ(error([] { LoadMeshFile(kMeshes + "/open_box.obj"); }),
            kMeshes + "/open_box.obj: is not a closed mesh: the edge [1,0,1] - [0,0,1] belongs to 1 triangle (a closed "
                      "surface has 2); 4 such edges");
  EXPECT_EQ(error([] { ParseMeshBytes("", "stl", "m.stl"); }), "m.stl: the mesh file is empty");
  EXPECT_EQ(error([] { LoadMeshFile(kMeshes + "/cube.obj", Eigen::Vector3d(1, 0, 1)); }),
            kMeshes + "/cube.obj: scale must be finite and > 0 per axis, got [1,0,1]");
  const std::string garbage = error([] { ParseMeshBytes("this is not a mesh at all", "stl", "g.stl"); });
  EXPECT_EQ(garbage.rfind("g.stl: ", 0), 0u) << garbage;
}

// The franka convention: cylinder + two end-cap spheres = one capsule.
TEST(UrdfRobot, CapsuleFusionIsTheSameSet) {
  const std::string link = R"(
    <collision name="arm"><origin xyz="0.1 0.2 0.3" rpy="0.3 -0.4 0.5"/><geometry><cylinder radius="0.06" length="0.4"/></geometry></collision>
    <collision name="arm_a"><origin xyz="XA"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="arm_b"><origin xyz="XB"/><geometry><sphere radius="0.06"/></geometry></collision>)";
  const Pose X_LG(Eigen::Vector3d(0.1, 0.2, 0.3),
                  (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix());
  auto at = [&](double z) {
    const Eigen::Vector3d p = X_LG * Eigen::Vector3d(0, 0, z);
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", p.x(), p.y(), p.z());
    return std::string(buf);
  };
  std::string xml = link;
  xml.replace(xml.find("XA"), 2, at(-0.2));
  xml.replace(xml.find("XB"), 2, at(0.2));
  const UrdfRobot fused = Parse(Arm(xml));
  ASSERT_EQ(fused.model.num_primitives(), 1);
  EXPECT_EQ(fused.model.shapes[0].type(), ShapeType::kCapsule);
  EXPECT_EQ(fused.model.attachments[0].name, "arm");
  EXPECT_EQ(fused.sources[0].element, "capsule (fused)");
  UrdfRobotOptions off;
  off.fuse_capsules = false;
  const UrdfRobot apart = Parse(Arm(xml), off);
  ASSERT_EQ(apart.model.num_primitives(), 3);
  EXPECT_EQ(apart.model.shapes[0].type(), ShapeType::kCylinder);
  // FCL: the distance from a probe to the capsule is the smallest distance to
  // the three originals, on random probe poses around the link.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Shape probe = Shape::Box(Eigen::Vector3d(0.05, 0.1, 0.02));
  fcl_oracle::FclDistanceOptions tight;
  tight.gjk_tolerance = 1e-12;
  tight.gjk_max_iterations = 1000;
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const Pose X(Eigen::Vector3d(0.1, 0.2, 0.3) + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                 Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix());
    const double d_caps = fcl_oracle::FclDistance(fused.model.shapes[0], fused.model.attachments[0].X_LP, probe, X, tight).distance;
    if (d_caps <= 1e-3) continue;  // separated probes: the distance to a union is the smallest distance
    double d_min = 1e9;
    for (int k = 0; k < 3; ++k) {
      d_min = std::min(d_min, fcl_oracle::FclDistance(apart.model.shapes[k], apart.model.attachments[k].X_LP, probe, X, tight).distance);
    }
    EXPECT_NEAR(d_caps, d_min, 1e-9) << i;
    ++compared;
  }
  EXPECT_GT(compared, 150);
  // Spheres of another radius or off the caps are not fused.
  std::string other = xml;
  other.replace(other.rfind("0.06"), 4, "0.07");
  EXPECT_EQ(Parse(Arm(other)).model.num_primitives(), 2 + 1);
}

TEST(UrdfRobot, PackagePathsResolve) {
  const fs::path root = fs::temp_directory_path() / "tvcbf_urdf_robot_test";
  fs::remove_all(root);
  fs::create_directories(root / "a" / "mypkg" / "meshes");
  fs::create_directories(root / "b" / "otherpkg");
  fs::copy_file(kMeshes + "/cube.obj", root / "a" / "mypkg" / "meshes" / "cube.obj");
  UrdfRobotOptions o;
  o.use_ros_package_path = false;
  o.package_dirs = {(root / "b").string(), (root / "a").string()};
  const std::string xml = Arm(R"(<collision><geometry><mesh filename="package://mypkg/meshes/cube.obj"/></geometry></collision>)");
  const UrdfRobot r = Parse(xml, o);
  EXPECT_EQ(r.sources[0].file, (root / "a" / "mypkg" / "meshes" / "cube.obj").string());
  // From ROS_PACKAGE_PATH when package_dirs does not have it.
  UrdfRobotOptions env;
  setenv("ROS_PACKAGE_PATH", ((root / "b").string() + ":" + (root / "a").string()).c_str(), 1);
  EXPECT_EQ(Parse(xml, env).sources[0].file, (root / "a" / "mypkg" / "meshes" / "cube.obj").string());
  unsetenv("ROS_PACKAGE_PATH");
  o.package_dirs = {(root / "b").string()};
  EXPECT_EQ(ErrorOf(xml, o), "toy.urdf: link \"l1\" <collision> 0: mesh \"package://mypkg/meshes/cube.obj\" resolves nowhere "
                             "(looked in: " + (root / "b" / "mypkg" / "meshes" / "cube.obj").string() + ")");
  fs::remove_all(root);
}

// Malformed URDFs, each with the exact message.
TEST(UrdfRobot, MalformedCorpus) {
  struct Case {
    std::string link, message;
  };
  const std::string L = "toy.urdf: link \"l1\" <collision> 0";
  const std::vector<Case> corpus = {
      {R"(<collision><geometry><mesh filename="missing.stl"/></geometry></collision>)",
       L + ": mesh \"missing.stl\" not found (" + kMeshes + "/missing.stl)"},
      {R"(<collision><geometry><mesh filename="cube.obj" scale="1 -1 1"/></geometry></collision>)",
       L + ": mesh scale must be 3 finite numbers > 0, got \"1 -1 1\""},
      {R"(<collision><geometry><mesh filename="cube.obj" scale="1 1"/></geometry></collision>)",
       L + ": mesh scale must be 3 finite numbers > 0, got \"1 1\""},
      {R"(<collision><geometry><torus radius="1"/></geometry></collision>)",
       L + ": unknown geometry <torus> (expected sphere, box, cylinder, capsule or mesh)"},
      {R"(<collision><geometry><mesh filename="package://nopkg/x.stl"/></geometry></collision>)",
       L + ": mesh \"package://nopkg/x.stl\" resolves nowhere (looked in: no package_dirs and no ROS_PACKAGE_PATH)"},
      {R"(<collision><geometry><mesh filename="package://nopkg"/></geometry></collision>)",
       L + ": mesh \"package://nopkg\" must be package://NAME/path"},
      {R"(<collision><geometry><box size="0.1 0 0.1"/></geometry></collision>)",
       L + ": box size must be 3 finite numbers > 0, got \"0.1 0 0.1\""},
      {R"(<collision><origin xyz="0 nan 0"/><geometry><sphere radius="1"/></geometry></collision>)",
       L + ": origin xyz must be 3 finite numbers, got \"0 nan 0\""},
      {R"(<collision><origin rpy="0 0"/><geometry><sphere radius="1"/></geometry></collision>)",
       L + ": origin rpy must be 3 finite numbers, got \"0 0\""},
      {R"(<collision><geometry><sphere radius="-2"/></geometry></collision>)",
       L + ": sphere radius must be a finite number > 0, got \"-2\""},
      {R"(<collision><geometry><cylinder radius="0.1"/></geometry></collision>)", L + ": cylinder length is required"},
      {R"(<collision name="c"><geometry/></collision>)",
       "toy.urdf: link \"l1\" <collision> 0 (\"c\"): <geometry> is empty (expected sphere, box, cylinder, capsule or mesh)"},
      {R"(<collision></collision>)", L + ": <geometry> is required"},
      {R"(<collision><geometry><sphere radius="1"/><box size="1 1 1"/></geometry></collision>)",
       L + ": <geometry> must hold one shape, got <sphere> and <box>"},
      {R"(<collision><geometry><mesh filename="open_box.obj"/></geometry></collision>)",
       L + ": mesh \"open_box.obj\": " + kMeshes + "/open_box.obj: is not a closed mesh: the edge [1,0,1] - [0,0,1] belongs "
           "to 1 triangle (a closed surface has 2); 4 such edges"},
      {R"(<collision><geometry><mesh/></geometry></collision>)", L + ": mesh filename is required"},
  };
  for (const Case& c : corpus) EXPECT_EQ(ErrorOf(Arm(c.link)), c.message) << c.link;
  EXPECT_EQ(ErrorOf("<robot name=\"x\"><link name=\"a\"></robot>").rfind("toy.urdf: not a valid URDF: XML error", 0), 0u);
  UrdfRobotOptions bad;
  bad.hull_max_faces = 40;
  EXPECT_EQ(ErrorOf(Arm(""), bad), "toy.urdf: hull_max_faces must be between 6 and 32, got 40");
}

TEST(UrdfRobot, ChainWithoutBaseLinkStartsAtTheRoot) {
  UrdfRobotOptions o;
  o.tip_link = "l2";
  const UrdfRobot r = ParseUrdfRobot(Arm(""), o, "toy.urdf", kMeshes);
  EXPECT_EQ(r.model.chain.frame(0).name, "base");
  EXPECT_EQ(r.model.chain.nq(), 2);
}

}  // namespace
}  // namespace tvcbf::io

namespace tvcbf::io {
namespace {

// Inputs that made assimp 5.2.5 loop, read out of bounds or crash, and URDF
// joint cycles that made the chain walk endless (fuzz/README.md): each is a
// clear error now.
TEST(UrdfRobot, FuzzFindingsAreErrors) {
  auto mesh_error = [](const std::string& bytes, const std::string& hint) {
    try {
      ParseMeshBytes(bytes, hint, "m");
    } catch (const MeshError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(mesh_error("<COLLADA><library_geometries><geometry><mesh><triangles count=\"1\"><p>x</p></triangles></mesh>"
                       "</geometry></library_geometries></COLLADA>",
                       "dae"),
            "m: Collada <p> holds a non-integer \"x\"");
  EXPECT_EQ(mesh_error("<COLLADA><library_geometries><geometry id=\"g\"><mesh><source id=\"s\"><float_array id=\"a\"/>"
                       "<technique_common><accessor source=\"#a\" count=\"3\" stride=\"3\"/></technique_common></source>"
                       "</mesh></geometry></library_geometries></COLLADA>",
                       "dae"),
            "m: Collada <float_array> count must be >= 1 and equal its 0 numbers, got none");
  EXPECT_EQ(mesh_error("<COLLADA><library_geometries><geometry><mesh><source id=\"s\"><float_array id=\"a\" count=\"3\">0 0 0"
                       "</float_array><technique_common><accessor source=\"#a\" count=\"3\" stride=\"3\"/></technique_common>"
                       "</source></mesh></geometry></library_geometries></COLLADA>",
                       "stl"),  // Collada content under another name is checked too
            "m: Collada <accessor> of \"#a\" reaches beyond its 3 values");
  EXPECT_EQ(mesh_error("<COLLADA><library_geometries><geometry><mesh><triangles count=\"99999999\"><p>0 1 2</p></triangles>"
                       "</mesh></geometry></library_geometries></COLLADA>",
                       "dae"),
            "m: Collada <triangles> count 99999999 exceeds its 3 indices");
  EXPECT_EQ(mesh_error("<COLLADA><x count=\"1e9\"/></COLLADA>", "dae"),
            "m: Collada <x> count must be a non-negative integer below 1e9, got \"1e9\"");
  // OBJ material libraries are dropped (no file is opened, no crash).
  const std::string obj = "mtllib none.mtl\nmap_Kd y\n";
  EXPECT_EQ(mesh_error(obj, "obj").rfind("m: ", 0), 0u);
  const TriangleMesh cube = LoadMeshFile(kMeshes + "/cube.obj");
  std::ifstream in(kMeshes + "/cube.obj");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(ParseMeshBytes("mtllib /etc/passwd\n" + text, "obj", "m").vertices.size(), cube.vertices.size());
  // Joint cycles.
  const std::vector<std::pair<std::string, std::string>> cycles = {
      {R"(<robot name="c"><link name="base"/><link name="l1"/><link name="l2"/>
<joint name="j1" type="fixed"><parent link="base"/><child link="l1"/></joint>
<joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/></joint>
<joint name="j3" type="fixed"><parent link="l2"/><child link="l1"/></joint></robot>)", ""},
      {R"(<robot name="c"><link name="base"/><link name="a"/>
<joint name="s" type="fixed"><parent link="a"/><child link="a"/></joint></robot>)", "a"}};
  for (const auto& [xml, tip] : cycles) {
    UrdfRobotOptions o;
    o.base_link = "base";
    o.tip_link = tip;
    try {
      ParseUrdfRobot(xml, o, "c.urdf", kMeshes);
      ADD_FAILURE() << "no error";
    } catch (const UrdfError& e) {
      EXPECT_NE(std::string(e.what()).find("not a tree"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace tvcbf::io
