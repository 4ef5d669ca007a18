// Convex hulls (qhull) and hull polytopes, against closed forms, brute force
// and FCL: containment of every input point, exact hulls of known solids,
// the outer approximation's containment and its Hausdorff error (checked on
// sampled points), and alpha* of the hull polytope against FCL's convex of
// the same points (bracketed by fcl::distance on the scaled shapes).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "tvcbf/collision/scaling.h"
#include "tvcbf/common/check.h"
#include "tvcbf/hull/convex_hull.h"
#include "fcl_oracle.h"  // FCL (convex, sphere, distance, collide) and the certified reference

namespace tvcbf {
namespace {

using Points = std::vector<Eigen::Vector3d>;

Points CylinderPoints(double r, double len, int segments) {
  Points p;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * std::numbers::pi * i / segments;
    for (double z : {-0.5 * len, 0.5 * len}) p.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return p;
}

Points RandomCloud(std::mt19937& rng, int n, const Eigen::Vector3d& centre) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.2, 1.0);
  Points p;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d(g(rng), g(rng), g(rng));
    p.push_back(centre + u(rng) * Eigen::Vector3d(0.3, 0.2, 0.1).cwiseProduct(d.normalized()));
  }
  return p;
}

// Largest violation of the polytope's inequalities by points given in the mesh frame.
double MaxViolation(const HullPolytope& hp, const Points& pts) {
  double worst = -1;
  for (const auto& p : pts) {
    const Eigen::Vector3d x = p - hp.p_MC;
    for (int i = 0; i < hp.shape.num_halfspaces(); ++i) {
      worst = std::max(worst, hp.shape.normals()[i].dot(x) - hp.shape.offsets()[i]);
    }
  }
  return worst;
}

TEST(ConvexHull, CubeIsExactWithSixFacets) {
  Points p;
  for (int k = 0; k < 8; ++k) p.emplace_back(k & 1 ? 1.0 : 0.0, k & 2 ? 2.0 : 0.0, k & 4 ? 3.0 : 0.0);
  p.emplace_back(0.5, 1.0, 1.5);  // interior point: not a vertex
  p.emplace_back(0.5, 1.0, 0.0);  // on a face: not a vertex
  const ConvexHull h = ComputeConvexHull(p);
  EXPECT_EQ(h.num_facets(), 6);
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_NEAR(h.volume, 6.0, 1e-12);
  EXPECT_LT((h.centroid - Eigen::Vector3d(0.5, 1.0, 1.5)).norm(), 1e-12);
  const HullPolytope hp = PolytopeFromHull(h);
  EXPECT_FALSE(hp.approximated);
  EXPECT_EQ(hp.hausdorff, 0.0);
  EXPECT_EQ(hp.shape.num_halfspaces(), 6);
  EXPECT_LE(MaxViolation(hp, p), 1e-12);
  // The same set as a box: equal gauges everywhere.
  const Shape box = Shape::Box(Eigen::Vector3d(1, 2, 3));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    EXPECT_NEAR(hp.shape.Gauge(x), box.Gauge(x), 1e-12);
  }
}

TEST(ConvexHull, DistanceToHullMatchesClosedFormForACube) {
  Points p;
  for (int k = 0; k < 8; ++k) p.emplace_back(k & 1 ? 1.0 : -1.0, k & 2 ? 1.0 : -1.0, k & 4 ? 1.0 : -1.0);
  const ConvexHull h = ComputeConvexHull(p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4, 4);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const double expect = (x.cwiseAbs() - Eigen::Vector3d::Ones()).cwiseMax(0.0).norm();  // box distance
    EXPECT_NEAR(DistanceToHull(h, x), expect, 1e-12) << x.transpose();
  }
}

TEST(ConvexHull, EveryPointInsideTheExactAndTheApproximatedPolytope) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Points p = RandomCloud(rng, 50 + 40 * trial, Eigen::Vector3d(0.1 * trial, -0.2, 0.05));
    const ConvexHull h = ComputeConvexHull(p);
    for (int budget : {6, 12, 20, 32}) {
      const HullPolytope hp = PolytopeFromHull(h, budget);
      EXPECT_LE(hp.shape.num_halfspaces(), budget);
      EXPECT_EQ(hp.approximated, h.num_facets() > budget);
      EXPECT_LE(MaxViolation(hp, p), 1e-9) << "trial " << trial << " budget " << budget;
      // The body origin (the centroid) is strictly inside the hull.
      EXPECT_LT(hp.shape.Gauge(Eigen::Vector3d::Zero()), 1e-12);
    }
  }
}

TEST(ConvexHull, HausdorffErrorIsTheLargestDistanceOfSampledPoints) {
  std::mt19937 rng(17);
  const Points p = CylinderPoints(0.05, 0.12, 48);  // 50 facets: approximated at 32
  const ConvexHull h = ComputeConvexHull(p);
  ASSERT_EQ(h.num_facets(), 50);
  for (int budget : {8, 16, 32}) {
    const HullPolytope hp = PolytopeFromHull(h, budget);
    ASSERT_TRUE(hp.approximated);
    ASSERT_GT(hp.hausdorff, 0.0);
    // Samples of the polytope (vertices and random convex combinations):
    // none is farther from the hull than the reported error, and the vertices
    // attain it.
    const auto& V = hp.shape.vertices();
    double at_vertices = 0;
    for (const auto& v : V) at_vertices = std::max(at_vertices, DistanceToHull(h, v + hp.p_MC));
    EXPECT_NEAR(at_vertices, hp.hausdorff, 1e-15);
    std::uniform_int_distribution<size_t> pick(0, V.size() - 1);
    std::uniform_real_distribution<double> w(0, 1);
    for (int s = 0; s < 2000; ++s) {
      const double a = w(rng), b = w(rng) * (1 - a);
      const Eigen::Vector3d x = a * V[pick(rng)] + b * V[pick(rng)] + (1 - a - b) * V[pick(rng)] + hp.p_MC;
      EXPECT_LE(DistanceToHull(h, x), hp.hausdorff * (1 + 1e-12));
    }
    // Never worse than the starting bounding box (its side edges are
    // r (sqrt(2) - 1) from the cylinder's axis circle).
    EXPECT_LT(hp.hausdorff, 0.05 * (std::sqrt(2.0) - 1) + 1e-12) << budget;
  }
  EXPECT_LT(PolytopeFromHull(h, 32).hausdorff, PolytopeFromHull(h, 8).hausdorff);
  EXPECT_LT(PolytopeFromHull(h, 32).hausdorff, 1e-3);  // 1.4% of the radius
}

// alpha* of an exact hull polytope against a sphere, bracketed by FCL on
// FCL's convex of the raw points (GJK's support runs over the points).
TEST(ConvexHull, ExactHullScalingMatchesFcl) {
  std::mt19937 rng(29);
  // A coarse cloud whose hull fits the budget exactly.
  Points pts;
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 12; ++i) pts.push_back(Eigen::Vector3d(0.2 * g(rng), 0.1 * g(rng), 0.15 * g(rng)));
  const ConvexHull h = ComputeConvexHull(pts);
  ASSERT_LE(h.num_facets(), 32);
  const HullPolytope hp = PolytopeFromHull(h);
  ASSERT_FALSE(hp.approximated);
  const Shape sphere = Shape::Sphere(0.07);
  auto convex_at = [&](double s) {
    // The points scaled by s about the centroid, as an FCL convex (faces unused by GJK's support).
    auto verts = std::make_shared<std::vector<Eigen::Vector3d>>();
    for (const auto& p : pts) verts->push_back(s * (p - hp.p_MC));
    auto faces = std::make_shared<std::vector<int>>();
    for (const auto& f : h.facets) {
      faces->push_back(static_cast<int>(f.size()));
      for (int id : f) {
        // map hull vertex -> its index among pts
        for (size_t k = 0; k < pts.size(); ++k) {
          if ((pts[k] - h.vertices[id]).norm() == 0) {
            faces->push_back(static_cast<int>(k));
            break;
          }
        }
      }
    }
    return std::make_shared<fcl::Convexd>(verts, h.num_facets(), faces);
  };
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0, touching = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Quaterniond qa = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Pose X_WC(Eigen::Vector3d(u(rng), u(rng), u(rng)), qa.toRotationMatrix());
    const Pose X_WS(X_WC.translation() + 0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Matrix3d::Identity());
    const ScalingResult r = ComputeScaling(hp.shape, X_WC, sphere, X_WS);
    ASSERT_TRUE(r.ok());
    auto collide = [&](double s) {
      fcl::CollisionObjectd a(convex_at(s), X_WC.rotation(), X_WC.translation());
      fcl::CollisionObjectd b(std::make_shared<fcl::Sphered>(s * 0.07), Eigen::Matrix3d::Identity(), X_WS.translation());
      fcl::CollisionRequestd req;
      fcl::CollisionResultd res;
      return fcl::collide(&a, &b, req, res) > 0;
    };
    auto dist = [&](double s) {
      fcl::CollisionObjectd a(convex_at(s), X_WC.rotation(), X_WC.translation());
      fcl::CollisionObjectd b(std::make_shared<fcl::Sphered>(s * 0.07), Eigen::Matrix3d::Identity(), X_WS.translation());
      fcl::DistanceRequestd req;
      fcl::DistanceResultd res;
      fcl::distance(&a, &b, req, res);
      return res.min_distance;
    };
    EXPECT_GT(dist(r.alpha * (1 - 1e-6)), 0.0) << trial;   // separated just below alpha*
    // Overlapping just above alpha*; FCL 0.7's GJK sometimes reports a
    // separation of overlapping convexes (tests/fcl_oracle.h), so this side
    // is counted, and alpha* is also compared with the certified reference.
    if (dist(r.alpha * (1 + 1e-6)) <= 1e-9 || collide(r.alpha * (1 + 1e-6))) ++touching;
    const fcl_oracle::ReferenceResult ref = fcl_oracle::ReferenceScaling(hp.shape, X_WC, sphere, X_WS);
    if (ref.source != fcl_oracle::ReferenceSource::kUnresolved) {
      EXPECT_NEAR(r.alpha, ref.alpha, 1e-7 * ref.alpha) << trial;
      ++checked;
    }
  }
  EXPECT_GE(checked, 195);
  EXPECT_GE(touching, 190);
}

TEST(ConvexHull, BadInputNamesTheField) {
  Points few = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  try {
    ComputeConvexHull(few, "mesh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "mesh must have at least 4 points, got 3");
  }
  Points flat = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d(1, 1, 0)};
  try {
    ComputeConvexHull(flat, "mesh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh must span 3 dimensions"), std::string::npos) << e.what();
  }
  Points nan = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, std::nan(""), 0), Eigen::Vector3d::UnitZ()};
  try {
    ComputeConvexHull(nan, "mesh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "mesh[2] must be finite, got [0,nan,0]");
  }
  Points cube;
  for (int k = 0; k < 8; ++k) cube.emplace_back(k & 1, k & 2 ? 1 : 0, k & 4 ? 1 : 0);
  const ConvexHull h = ComputeConvexHull(cube);
  try {
    PolytopeFromHull(h, 5);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "hull_max_faces must be between 6 and 32, got 5");
  }
}

}  // namespace
}  // namespace tvcbf
