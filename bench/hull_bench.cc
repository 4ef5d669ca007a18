// Collision geometry from URDF (docs/benchmarks.md, docs/robots.md):
//  * UrdfLoad: LoadUrdfRobot of a 7-link arm with one mesh per link of
//    ~1,000 triangles each (a bumpy closed surface, so every hull exceeds the
//    face budget and is approximated), hulls and approximations included;
//    target < 100 ms.
//  * HullPolytope: ComputeConvexHull + PolytopeFromHull of one such mesh.
//  * HullScaling/<faces>/<B>: alpha* + both gradients (ComputeScaling,
//    default settings) of a hull polytope with at most <faces> half-spaces
//    against a sphere, a capsule, a box and another hull, cycling through 16
//    poses (8 separated, 8 overlapping); target < 3 us at <= 32 faces.
// The UR5e scenarios' whole tick (URDF model, mesh wrist, self-collision
// rows) is in arm_bench.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/hull/convex_hull.h"
#include "tvcbf/io/mesh_file.h"
#include "tvcbf/io/urdf_robot.h"

namespace {

namespace fs = std::filesystem;

// A closed bumpy "potato" of about 2 * rings * segments triangles around the origin.
tvcbf::TriangleMesh Potato(int rings, int segments, unsigned seed, const Eigen::Vector3d& axes) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> bump(0.9, 1.1);
  tvcbf::TriangleMesh m;
  m.vertices.push_back(Eigen::Vector3d(0, 0, -axes.z()));
  for (int r = 1; r < rings; ++r) {
    const double th = std::numbers::pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double ph = 2 * std::numbers::pi * s / segments;
      m.vertices.push_back(bump(rng) * Eigen::Vector3d(axes.x() * std::sin(th) * std::cos(ph), axes.y() * std::sin(th) * std::sin(ph),
                                                       -axes.z() * std::cos(th)));
    }
  }
  m.vertices.push_back(Eigen::Vector3d(0, 0, axes.z()));
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) m.triangles.push_back({0, at(1, s + 1), at(1, s)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      m.triangles.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      m.triangles.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
  }
  for (int s = 0; s < segments; ++s) m.triangles.push_back({top, at(rings - 1, s), at(rings - 1, s + 1)});
  return m;
}

// A 7-joint arm URDF whose every link carries one ~1,000-triangle mesh.
std::string WriteSevenMeshArm() {
  const fs::path dir = fs::temp_directory_path() / "tvcbf_hull_bench";
  fs::create_directories(dir / "meshes");
  std::string links, prev = "base";
  std::string urdf = "<robot name=\"seven\">\n<link name=\"base\"/>\n";
  for (int i = 1; i <= 7; ++i) {
    const tvcbf::TriangleMesh mesh = Potato(21, 24, 100 + i, Eigen::Vector3d(0.05, 0.05, 0.12));  // 960 triangles
    std::ofstream(dir / "meshes" / ("link" + std::to_string(i) + ".stl"), std::ios::binary) << tvcbf::io::ToBinaryStl(mesh);
    const std::string l = "link" + std::to_string(i);
    urdf += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"" + prev + "\"/><child link=\"" + l +
            "\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"0 " + (i % 2 ? "0 1" : "1 0") +
            "\"/><limit lower=\"-2\" upper=\"2\" velocity=\"2\" effort=\"50\"/></joint>\n";
    urdf += "<link name=\"" + l + "\"><collision><origin xyz=\"0 0 0.1\"/><geometry><mesh filename=\"meshes/" + l +
            ".stl\"/></geometry></collision></link>\n";
    prev = l;
  }
  urdf += "</robot>\n";
  const fs::path file = dir / "seven.urdf";
  std::ofstream(file) << urdf;
  return file.string();
}

void BM_UrdfLoad(benchmark::State& state) {
  const std::string file = WriteSevenMeshArm();
  tvcbf::io::UrdfRobotOptions o;
  o.base_link = "base";
  o.tip_link = "link7";
  double hausdorff = 0;
  int facets = 0;
  for (auto _ : state) {
    const tvcbf::io::UrdfRobot r = tvcbf::io::LoadUrdfRobot(file, o);
    benchmark::DoNotOptimize(r.model.shapes.data());
    hausdorff = 0;
    facets = 0;
    for (const auto& s : r.sources) {
      hausdorff = std::max(hausdorff, s.hausdorff);
      facets = std::max(facets, s.hull_facets);
    }
  }
  state.counters["max_hull_facets"] = facets;
  state.counters["max_hausdorff_mm"] = 1e3 * hausdorff;
}
BENCHMARK(BM_UrdfLoad)->Unit(benchmark::kMillisecond);

void BM_HullPolytope(benchmark::State& state) {
  const tvcbf::TriangleMesh mesh = Potato(21, 24, 101, Eigen::Vector3d(0.05, 0.05, 0.12));
  const int faces = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const tvcbf::HullPolytope p = tvcbf::HullPolytopeOf(mesh.vertices, faces);
    benchmark::DoNotOptimize(p.hausdorff);
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}
BENCHMARK(BM_HullPolytope)->Arg(16)->Arg(32)->Unit(benchmark::kMillisecond);

tvcbf::Shape HullShape(int faces, unsigned seed) {
  return tvcbf::HullPolytopeOf(Potato(21, 24, seed, Eigen::Vector3d(0.05, 0.06, 0.12)).vertices, faces).shape;
}

void BM_HullScaling(benchmark::State& state, const char* other) {
  const int faces = static_cast<int>(state.range(0));
  const tvcbf::Shape A = HullShape(faces, 7);
  const std::string o(other);
  const tvcbf::Shape B = o == "sphere"    ? tvcbf::Shape::Sphere(0.05)
                         : o == "capsule" ? tvcbf::Shape::Capsule(0.04, 0.2)
                         : o == "box"     ? tvcbf::Shape::Box(Eigen::Vector3d(0.1, 0.2, 0.05))
                                          : HullShape(faces, 8);
  // 16 poses: B at alpha* targets in [1.1, 2.5] (8) and [0.3, 0.9] (8) along random directions.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<tvcbf::Pose> XA, XB;
  for (int k = 0; k < 16; ++k) {
    const tvcbf::Pose X_WA(Eigen::Vector3d(u(rng), u(rng), u(rng)),
                           Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix());
    const Eigen::Matrix3d R_B = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const tvcbf::ScalingResult unit = tvcbf::ComputeScaling(A, X_WA, B, tvcbf::Pose(X_WA.translation() + dir, R_B));
    const double target = k < 8 ? 1.1 + 0.2 * k : 0.3 + 0.075 * (k - 8);
    XA.push_back(X_WA);
    XB.emplace_back(X_WA.translation() + (target / unit.alpha) * dir, R_B);
  }
  size_t i = 0;
  for (auto _ : state) {
    const tvcbf::ScalingResult r = tvcbf::ComputeScaling(A, XA[i], B, XB[i]);
    benchmark::DoNotOptimize(r.grad_A.data());
    benchmark::DoNotOptimize(r.grad_B.data());
    i = (i + 1) % XA.size();
  }
  state.counters["faces"] = A.num_halfspaces();
}
BENCHMARK_CAPTURE(BM_HullScaling, sphere, "sphere")->Arg(8)->Arg(16)->Arg(32);
BENCHMARK_CAPTURE(BM_HullScaling, capsule, "capsule")->Arg(8)->Arg(16)->Arg(32);
BENCHMARK_CAPTURE(BM_HullScaling, box, "box")->Arg(8)->Arg(16)->Arg(32);
BENCHMARK_CAPTURE(BM_HullScaling, hull, "hull")->Arg(8)->Arg(16)->Arg(32);

}  // namespace

BENCHMARK_MAIN();
