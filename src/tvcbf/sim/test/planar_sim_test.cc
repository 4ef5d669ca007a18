#include "tvcbf/sim/planar_sim.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tvcbf/fcl/fcl_geometry.h"

namespace tvcbf::sim {
namespace {

// A robot sphere (R = 0.5) driven at a constant 1 m/s along +x with no
// safety filter, towards a static sphere (R = 1) whose centre is `gap_y`
// off the robot's line: they touch iff |gap_y| < 1.5.
Scenario StraightLine(double gap_y) {
  Scenario s;
  s.name = "straight";
  s.dt = 0.01;
  s.plant_substeps = 10;
  s.duration = 8;
  s.robot.shapes = {Shape::Sphere(0.5)};
  s.robot.start = Eigen::Vector3d(0, 0, 0);
  s.robot.u_min = Eigen::Vector2d::Constant(-2);
  s.robot.u_max = Eigen::Vector2d::Constant(2);
  s.reference.type = ReferenceType::kConstant;
  s.reference.u = Eigen::Vector2d(1, 0);
  ObstacleSpec o;
  o.shapes = {Shape::Sphere(1.0)};
  o.motion.p0 = Eigen::Vector3d(5, gap_y, 0);
  s.obstacles = {o};
  s.estimator.type = EstimatorType::kTruth;
  s.controller.type = ControllerType::kNone;
  return s;
}

TEST(PlanarSim, CollisionDetectedAtTheAnalyticTime) {
  // Head on: contact when 5 - x = 1.5, i.e. at t = 3.5 s (x = t).
  const RunResult r = RunScenario(StraightLine(0.0));
  EXPECT_TRUE(r.summary.collided);
  EXPECT_NEAR(r.summary.first_collision_time, 3.5, 1.5e-3);  // substeps of 1 ms
  EXPECT_LT(r.summary.min_distance, -0.5);                   // deep penetration later in the run
  EXPECT_LT(r.summary.min_h_true, 0);
}

TEST(PlanarSim, NearMissIsNotACollision) {
  // Passing 1 cm clear: the closest FCL distance is 0.01 m at t = 5 s.
  const RunResult r = RunScenario(StraightLine(1.51));
  EXPECT_FALSE(r.summary.collided);
  EXPECT_NEAR(r.summary.min_distance, 0.01, 1e-5);
  // h_true is alpha* - beta for two spheres: |d| / (R_A + R_B) - 1.03 at the closest tick.
  EXPECT_NEAR(r.summary.min_h_true, 1.51 / 1.5 - 1.03, 1e-6);
  EXPECT_NEAR(r.summary.min_h_true_time, 5.0, 1e-9);
  EXPECT_NEAR(r.summary.max_abs_y, 0.0, 1e-12);
  // The log's distance column is FCL's distance at each tick.
  const int c = r.log.column("dist_r0_o0_p0"), t = r.log.column("t");
  ASSERT_GE(c, 0);
  for (int i = 0; i < r.log.rows(); i += 37) {
    const double x = r.log.at(i, t);
    EXPECT_NEAR(r.log.at(i, c), std::hypot(5 - x, 1.51) - 1.5, 1e-6) << "t = " << x;
  }
}

TEST(PlanarSim, CollisionBetweenTicksIsCaughtBySubsteps) {
  // A thin wall crossed between two ticks: a 4 cm box at x = 5 and a robot
  // of radius 0.01 moving at 20 m/s covers 0.2 m per 10 ms tick, so the
  // ticks alone can straddle the wall; the 1 ms substeps cannot.
  Scenario s = StraightLine(0.0);
  s.robot.shapes = {Shape::Sphere(0.01)};
  s.robot.u_max = Eigen::Vector2d::Constant(30);
  s.reference.u = Eigen::Vector2d(20, 0);
  s.robot.start = Eigen::Vector3d(0.095, 0, 0);
  s.obstacles[0].shapes = {Shape::Box(Eigen::Vector3d(0.04, 4, 4))};
  s.duration = 0.5;
  const RunResult r = RunScenario(s);
  EXPECT_TRUE(r.summary.collided);
}

TEST(PlanarSim, SameSeedSameRunOtherSeedOtherNoise) {
  Scenario s = StraightLine(3.0);
  s.estimator.type = EstimatorType::kKalman;
  s.sensor.noise_std = 0.1;
  s.duration = 1;
  const RunResult a = RunScenario(s), b = RunScenario(s);
  s.seed = 2;
  const RunResult c = RunScenario(s);
  const int m = a.log.column("obs0_meas_x");
  ASSERT_GE(m, 0);
  bool differs = false;
  for (int i = 0; i < a.log.rows(); ++i) {
    EXPECT_EQ(a.log.at(i, m), b.log.at(i, m));
    differs = differs || a.log.at(i, m) != c.log.at(i, m);
  }
  EXPECT_TRUE(differs);
}

// Egocentric measurements: the sensor reports p_o - p_r (+ noise) and the
// estimate is mapped back to the world, so with the robot moving both
// frames must give the same world estimate (exactly, without noise, once
// the estimator has converged), and the logged measurement (world frame)
// has the sensor's noise about the truth in both frames.
TEST(PlanarSim, EgocentricMeasurementsMapBackToTheWorld) {
  Scenario s = StraightLine(3.0);
  s.estimator.type = EstimatorType::kKalman;
  s.obstacles[0].motion.velocity = Eigen::Vector3d(-2, 0.5, 0);
  s.duration = 3;
  s.sensor.noise_std = 0;
  s.sensor.frame = SensorFrame::kWorld;
  const RunResult w = RunScenario(s);
  s.sensor.frame = SensorFrame::kRobot;
  const RunResult e = RunScenario(s);
  const int ex = w.log.column("obs0_est_x"), ey = w.log.column("obs0_est_y"), vx = w.log.column("obs0_est_vx");
  const int tx = w.log.column("obs0_x"), t = w.log.column("t");
  for (int i = 100; i < w.log.rows(); ++i) {
    EXPECT_NEAR(w.log.at(i, ex), e.log.at(i, ex), 1e-3) << "t = " << w.log.at(i, t);
    EXPECT_NEAR(w.log.at(i, ey), e.log.at(i, ey), 1e-3);
    EXPECT_NEAR(e.log.at(i, vx), -2.0, 1e-2);
    // The estimate is the prediction one period ahead of the truth.
    EXPECT_NEAR(e.log.at(i, ex), e.log.at(i, tx) + 0.01 * -2.0, 2e-3);
  }
  // Noise: measured - true has the configured standard deviation in both frames.
  s.sensor.noise_std = 0.2;
  for (SensorFrame f : {SensorFrame::kWorld, SensorFrame::kRobot}) {
    s.sensor.frame = f;
    const RunResult r = RunScenario(s);
    const int mx = r.log.column("obs0_meas_x"), my = r.log.column("obs0_meas_y"), ty = r.log.column("obs0_y");
    double sum2 = 0;
    for (int i = 0; i < r.log.rows(); ++i) {
      sum2 += std::pow(r.log.at(i, mx) - r.log.at(i, tx), 2) + std::pow(r.log.at(i, my) - r.log.at(i, ty), 2);
    }
    const double std_est = std::sqrt(sum2 / (2 * r.log.rows()));
    EXPECT_NEAR(std_est, 0.2, 0.02) << (f == SensorFrame::kWorld ? "world" : "robot");
  }
}

TEST(PlanarSim, ValidationNamesTheField) {
  Scenario s = StraightLine(0);
  s.dt = -1;
  try {
    RunScenario(s);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dt must be finite and > 0, got -1"), std::string::npos) << e.what();
  }
  s = StraightLine(0);
  s.obstacles[0].motion.type = MotionType::kWaypoints;
  s.obstacles[0].motion.times = {0, 1, 1};
  s.obstacles[0].motion.points = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), Eigen::Vector3d::Ones()};
  EXPECT_THROW(RunScenario(s), std::invalid_argument);
  s = StraightLine(0);
  s.controller.type = ControllerType::kCircularCbf;  // no circle cover given
  try {
    RunScenario(s);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("controller.circles"), std::string::npos) << e.what();
  }
}

// estimator.type: pose_ekf on a planar robot: the obstacle's orientation is
// measured (noise about z only) and estimated; with danger pose the
// controller gets the orientation covariance (about z only), with danger
// paper it does not; bad values are rejected naming the field.
TEST(PlanarSim, PoseEkfEstimatesTheOrientationAndPassesItsCovariance) {
  Scenario s = StraightLine(2.5);
  s.duration = 3;
  s.obstacles[0].shapes = {Shape::Box(Eigen::Vector3d(3.0, 0.1, 1.0))};
  s.obstacles[0].motion.angular_velocity = Eigen::Vector3d(0, 0, 0.5);
  s.estimator.type = EstimatorType::kPoseEkf;
  s.sensor.noise_std = 0.005;
  s.sensor.rotation_noise_std = 0.05;
  s.controller.type = ControllerType::kTvcbf;
  s.controller.params.k = 2;
  RunOptions opt;
  opt.record_inputs = true;
  for (const DangerMode danger : {DangerMode::kPaper, DangerMode::kPose, DangerMode::kPoseExact}) {
    SCOPED_TRACE(EnumName(danger));
    s.controller.danger = danger;
    const RunResult r = RunScenario(s, opt);
    ASSERT_EQ(r.inputs.size(), static_cast<size_t>(r.log.rows()));
    const int t_col = r.log.column("t");
    double max_angle_error = 0;
    for (size_t i = 100; i < r.inputs.size(); ++i) {
      const ObstacleState& o = r.inputs[i].obstacles[0];
      const double t = r.log.at(static_cast<int>(i), t_col);
      // The estimate is predicted one period ahead of the truth.
      const Eigen::Matrix3d R_true = ExpSO3(Eigen::Vector3d(0, 0, 0.5 * (t + s.dt)));
      const Eigen::AngleAxisd err(o.X_WO.rotation() * R_true.transpose());
      max_angle_error = std::max(max_angle_error, err.angle());
      EXPECT_NEAR(o.w_WO.z(), 0.5, 0.25);  // the rate from 5 cm-rad noisy angles at 100 Hz
      EXPECT_TRUE(o.Sigma_p.allFinite() && o.Sigma_theta.allFinite() && o.Sigma_ptheta.allFinite());
      if (IsPoseDangerMode(danger)) {
        EXPECT_GT(o.Sigma_theta(2, 2), 1e-5);               // about z: the measured noise, filtered
        EXPECT_LT(o.Sigma_theta(2, 2), 0.05 * 0.05);
        EXPECT_LT(o.Sigma_theta(0, 0), 1e-3 * o.Sigma_theta(2, 2));  // x, y: measured exactly
      } else {
        EXPECT_EQ(o.Sigma_theta, Eigen::Matrix3d::Zero());
        EXPECT_EQ(o.Sigma_ptheta, Eigen::Matrix3d::Zero());
      }
    }
    EXPECT_LT(max_angle_error, 0.06);  // a few sigma of the filtered estimate
    EXPECT_GT(max_angle_error, 0.0);   // estimated, not the truth
  }
  // Bad values name the field.
  s.sensor.rotation_noise_std = -0.1;
  try {
    RunScenario(s);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sensor.rotation_noise_std must be finite and >= 0, got -0.1"), std::string::npos)
        << e.what();
  }
  s.sensor.rotation_noise_std = 0.05;
  s.estimator.angular_process_noise = 0;
  try {
    RunScenario(s);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("estimator.angular_process_noise"), std::string::npos) << e.what();
  }
}

TEST(Motion, VelocityIsTheDerivativeOfPosition) {
  Motion wp;
  wp.type = MotionType::kWaypoints;
  wp.times = {0, 1, 3};
  wp.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(2, 4, 0)};
  Motion sn;
  sn.type = MotionType::kSinusoid;
  sn.p0 = Eigen::Vector3d(1, 2, 0);
  sn.velocity = Eigen::Vector3d(-1, 0, 0);
  sn.amplitude = Eigen::Vector3d(0, 0.5, 0);
  sn.frequency = 0.7;
  sn.phase = 0.3;
  sn.angular_velocity = Eigen::Vector3d(0, 0, 0.8);
  for (const Motion* m : {&wp, &sn}) {
    for (double t : {0.25, 0.9, 1.7, 2.6}) {
      const double h = 1e-6;
      const MotionState s = Evaluate(*m, t);
      const Eigen::Vector3d fd = (Evaluate(*m, t + h).X_WO.translation() - Evaluate(*m, t - h).X_WO.translation()) / (2 * h);
      EXPECT_LT((fd - s.v_WO).norm(), 1e-6) << "t = " << t;
    }
  }
  EXPECT_LT((Evaluate(wp, 2.0).X_WO.translation() - Eigen::Vector3d(2, 2, 0)).norm(), 1e-12);
  EXPECT_LT((Evaluate(wp, 10.0).X_WO.translation() - Eigen::Vector3d(2, 4, 0)).norm(), 1e-12);  // holds the last point
  // Rotation: yaw of 0.8 rad/s after 1 s.
  const Eigen::Matrix3d R = Evaluate(sn, 1.0).X_WO.rotation();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.8, 1e-12);
}

// IsStatic agrees with the motion itself: static exactly when the pose at
// several times equals the pose at 0.
TEST(Motion, IsStaticIffThePoseNeverChanges) {
  std::vector<Motion> cases(8);
  cases[0].velocity = Eigen::Vector3d(0, 0, 0);                       // constant velocity, zero
  cases[1].velocity = Eigen::Vector3d(0.1, 0, 0);                     // moving
  cases[2].angular_velocity = Eigen::Vector3d(0, 0, 0.5);             // spinning in place
  cases[3].type = MotionType::kWaypoints;                             // one point twice
  cases[3].times = {0, 1};
  cases[3].points = {Eigen::Vector3d(1, 2, 0), Eigen::Vector3d(1, 2, 0)};
  cases[4] = cases[3];
  cases[4].points[1].x() = 1.5;                                       // two points
  cases[5].type = MotionType::kSinusoid;                              // zero amplitude
  cases[5].frequency = 1;
  cases[6] = cases[5];
  cases[6].amplitude = Eigen::Vector3d(0, 0.2, 0);                    // oscillating
  cases[7] = cases[6];
  cases[7].frequency = 0;                                             // frozen sinusoid
  for (size_t i = 0; i < cases.size(); ++i) {
    bool moves = false;
    const Pose X0 = Evaluate(cases[i], 0).X_WO;
    for (double t : {0.3, 0.77, 1.5, 4.0}) {
      const Pose X = Evaluate(cases[i], t).X_WO;
      moves = moves || (X.translation() - X0.translation()).norm() > 1e-12 ||
              (X.rotation() - X0.rotation()).norm() > 1e-12;
    }
    EXPECT_EQ(IsStatic(cases[i]), !moves) << "case " << i;
  }
}

TEST(FclGeometry, SignedDistanceOfSpheresAndBoxes) {
  const FclShape a = MakeFclShape(Shape::Sphere(0.5)), b = MakeFclShape(Shape::Box(Eigen::Vector3d(2, 2, 2)));
  const Pose I;
  EXPECT_NEAR(FclSignedDistance(a, Pose(Eigen::Vector3d(3, 0, 0), Eigen::Matrix3d::Identity()), b, I), 1.5, 1e-6);
  // Penetrating by 0.2 along x: FCL's contact depth.
  EXPECT_NEAR(FclSignedDistance(a, Pose(Eigen::Vector3d(1.3, 0, 0), Eigen::Matrix3d::Identity()), b, I), -0.2, 1e-3);
}

}  // namespace
}  // namespace tvcbf::sim
