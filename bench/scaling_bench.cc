// Google Benchmark suite for ComputeScaling, and FCL's distance query on the
// same configurations for comparison.
//
// For every ordered pair of the 8 primitive types there are 16 fixed
// configurations (8 separated with alpha* in [1.1, 2.5], 8 overlapping with
// alpha* in [0.3, 0.9]; seeded, built once before any timing), cycled through
// in the timing loop. Benchmarks (names are parsed by scripts/benchmark_table.py):
//
//   BM_Scaling/<method>/<variant>/<A>/<B>
//       method  ipm | raycast   (each alone, no fallback to the other;
//                                raycast with closed_form = false)
//               auto            (the default: closed form for sphere /
//                                capsule / box pairs, else the ray cast;
//                                no fallback)
//       variant alpha           (compute_gradients = false)
//               grad            (alpha + both pose gradients)
//   BM_FclDistance/<A>/<B>      fcl::distance (GST_INDEP, nearest points,
//                               FCL's default tolerances) on the unscaled
//                               shapes at the same poses; FCL-representable
//                               types only (no padded polygon). For the
//                               overlapping half FCL stops once its GJK finds
//                               the intersection (distance -1, no depth).
//
// Run scripts/benchmark_table.py to produce docs/benchmarks.md.

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fcl_oracle.h"
#include "tvcbf/collision/scaling.h"

namespace tvcbf {
namespace {

constexpr int kSeparated = 8, kOverlapping = 8, kConfigs = kSeparated + kOverlapping;

std::vector<Shape> BenchShapes() {
  std::vector<Shape> shapes;
  shapes.push_back(Shape::Sphere(0.5));
  shapes.push_back(Shape::Capsule(0.2, 0.8));
  shapes.push_back(Shape::Cylinder(0.25, 0.7));
  shapes.push_back(Shape::Cone(0.9, 0.45));
  {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Vector3d axes(0.5, 0.35, 0.25);
    const Eigen::Matrix3d P = R * axes.cwiseInverse().cwiseAbs2().asDiagonal() * R.transpose();
    shapes.push_back(Shape::EllipsoidFromMatrix(0.5 * (P + P.transpose())));
  }
  shapes.push_back(Shape::Box(Eigen::Vector3d(0.9, 0.6, 0.4)));
  {
    // Truncated octahedron: 6 square + 8 hexagonal faces, 24 vertices.
    Eigen::MatrixXd A(14, 3);
    Eigen::VectorXd b(14);
    int row = 0;
    for (int i = 0; i < 3; ++i) {
      for (double s : {1.0, -1.0}) {
        A.row(row) = s * Eigen::Vector3d::Unit(i).transpose();
        b[row++] = 0.4;
      }
    }
    for (int k = 0; k < 8; ++k) {
      A.row(row) = Eigen::RowVector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1) / std::sqrt(3.0);
      b[row++] = 0.5;
    }
    shapes.push_back(Shape::Polytope(A, b));
  }
  {
    // Hexagon of circumradius 0.4 padded by 0.1.
    Eigen::MatrixXd C(6, 2);
    Eigen::VectorXd d(6);
    for (int k = 0; k < 6; ++k) {
      const double th = k * std::numbers::pi / 3;
      C.row(k) << std::cos(th), std::sin(th);
      d[k] = 0.4 * std::cos(std::numbers::pi / 6);
    }
    shapes.push_back(Shape::PaddedPolygon(C, d, 0.1));
  }
  return shapes;
}

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

struct Config {
  Pose X_WA, X_WB;
  double alpha = 0;
};

// kSeparated + kOverlapping configurations with prescribed alpha*, using the
// homogeneity of alpha* in r_B - r_A (alpha* at a unit offset from the IPM).
std::vector<Config> MakeConfigs(const Shape& A, const Shape& B, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::normal_distribution<double> g;
  ScalingSettings reference;
  reference.method = ScalingMethod::kInteriorPoint;
  reference.fallback_to_interior_point = false;
  reference.compute_gradients = false;
  std::vector<Config> configs;
  int attempts = 0;
  while (static_cast<int>(configs.size()) < kConfigs) {
    if (++attempts > 100 * kConfigs) throw std::runtime_error("MakeConfigs: IPM failed too often");
    Config c;
    c.X_WA = Pose(Eigen::Vector3d(2 * U(rng) - 1, 2 * U(rng) - 1, 2 * U(rng) - 1), RandomRotation(rng));
    c.X_WB.rotation() = RandomRotation(rng);
    const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    c.X_WB.translation() = c.X_WA.translation() + u;
    const ScalingResult r = ComputeScaling(A, c.X_WA, B, c.X_WB, reference);
    if (!r.ok() || !(r.alpha > 0)) continue;
    const bool separated = static_cast<int>(configs.size()) < kSeparated;
    c.alpha = separated ? 1.1 + 1.4 * U(rng) : 0.3 + 0.6 * U(rng);
    c.X_WB.translation() = c.X_WA.translation() + (c.alpha / r.alpha) * u;
    configs.push_back(c);
  }
  return configs;
}

ScalingSettings Settings(ScalingMethod method, bool gradients, bool closed_form) {
  ScalingSettings s;
  s.method = method;
  s.closed_form = closed_form;
  s.fallback_to_interior_point = false;
  s.compute_gradients = gradients;
  return s;
}

struct PairData {
  const Shape* A;
  const Shape* B;
  std::vector<Config> configs;
};

void RegisterAll(const std::vector<Shape>& shapes, std::vector<std::shared_ptr<PairData>>& keep) {
  const int n = static_cast<int>(shapes.size());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      auto data = std::make_shared<PairData>();
      data->A = &shapes[i];
      data->B = &shapes[j];
      data->configs = MakeConfigs(shapes[i], shapes[j], 1000 + 16 * i + j);
      keep.push_back(data);
      const std::string pair = std::string(shapes[i].type_name()) + "/" + std::string(shapes[j].type_name());
      struct Variant {
        ScalingMethod method;
        bool closed_form;
        const char* name;
      };
      for (const Variant& v : {Variant{ScalingMethod::kInteriorPoint, false, "ipm"},
                               Variant{ScalingMethod::kSupportRaycast, false, "raycast"},
                               Variant{ScalingMethod::kSupportRaycast, true, "auto"}}) {
        const char* mname = v.name;
        for (const bool grad : {false, true}) {
          const ScalingSettings settings = Settings(v.method, grad, v.closed_form);
          const std::string name = std::string("BM_Scaling/") + mname + (grad ? "/grad/" : "/alpha/") + pair;
          benchmark::RegisterBenchmark(name.c_str(), [data, settings](benchmark::State& state) {
            int k = 0, failures = 0;
            double iterations = 0;
            for (auto _ : state) {
              const Config& c = data->configs[k];
              k = (k + 1) % kConfigs;
              ScalingResult r = ComputeScaling(*data->A, c.X_WA, *data->B, c.X_WB, settings);
              failures += !r.ok();
              iterations += r.iterations;
              benchmark::DoNotOptimize(r);
            }
            state.counters["failures"] = failures;
            state.counters["iterations_per_call"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
          });
        }
      }
      if (fcl_oracle::FclRepresentable(shapes[i].type()) && fcl_oracle::FclRepresentable(shapes[j].type())) {
        benchmark::RegisterBenchmark(("BM_FclDistance/" + pair).c_str(), [data](benchmark::State& state) {
          std::vector<fcl::CollisionObjectd> a, b;
          for (const Config& c : data->configs) {
            a.push_back(fcl_oracle::MakeFclObject(*data->A, c.X_WA));
            b.push_back(fcl_oracle::MakeFclObject(*data->B, c.X_WB));
          }
          fcl::DistanceRequestd request;
          request.enable_nearest_points = true;
          request.gjk_solver_type = fcl::GST_INDEP;
          int k = 0;
          for (auto _ : state) {
            fcl::DistanceResultd result;
            benchmark::DoNotOptimize(fcl::distance(&a[k], &b[k], request, result));
            benchmark::DoNotOptimize(result);
            k = (k + 1) % kConfigs;
          }
        });
      }
    }
  }
}

}  // namespace
}  // namespace tvcbf

int main(int argc, char** argv) {
  // Shapes and configurations must outlive the benchmarks.
  static const std::vector<tvcbf::Shape> shapes = tvcbf::BenchShapes();
  static std::vector<std::shared_ptr<tvcbf::PairData>> keep;
  tvcbf::RegisterAll(shapes, keep);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
