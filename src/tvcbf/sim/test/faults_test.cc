// Fault behaviour of the harnesses (docs/safety.md): measurement dropouts,
// outliers, delays, an obstacle faster than the robot can escape. Each test
// runs a shipped scenario with the fault injected through its --set override
// and checks the documented behaviour in the log and the summary.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/barrier/barrier.h"
#include "tvcbf/sim/motion.h"
#include "tvcbf/sim/planar_sim.h"

namespace tvcbf::sim {
namespace {

Scenario Load(const std::string& name, const std::vector<std::string>& sets = {}) {
  return io::LoadScenario(std::string(TVCBF_SOURCE_DIR) + "/scenarios/" + name + ".yaml", sets);
}

int Row(const RunLog& log, double t) { return static_cast<int>(std::lround(t / (log.at(1, 0) - log.at(0, 0)))); }

double Col(const RunLog& log, int row, const std::string& name) {
  const int c = log.column(name);
  EXPECT_GE(c, 0) << name;
  return c >= 0 ? log.at(row, c) : std::nan("");
}

// Every command in the log is finite and inside U.
void ExpectBoundedCommands(const RunResult& r, const Scenario& s) {
  const int ux = r.log.column("u_x"), uy = r.log.column("u_y");
  ASSERT_GE(ux, 0);
  for (int i = 0; i < r.log.rows(); ++i) {
    const double u[2] = {r.log.at(i, ux), r.log.at(i, uy)};
    for (int a = 0; a < 2; ++a) {
      ASSERT_TRUE(std::isfinite(u[a])) << "row " << i;
      EXPECT_GE(u[a], s.robot.u_min[a] - 1e-9) << "row " << i;
      EXPECT_LE(u[a], s.robot.u_max[a] + 1e-9) << "row " << i;
    }
  }
}

TEST(Faults, DropoutCoastsCovarianceGrowsAndDangerPoseFollows) {
  // No measurement in [1.0, 1.5): the Kalman filter coasts on its constant-
  // velocity model, its covariance grows, and the noise-aware pose psi_D
  // stays on the k-ellipsoid of the growing covariance, moving away from the mean.
  const Scenario s = Load("circles_noise_aware", {"sensor.dropouts=[[1.0, 1.5]]"});
  const RunResult r = RunScenario(s, RunOptions{true});
  const auto& mc = r.summary.measurement_counts;
  EXPECT_EQ(mc.at("taken"), r.summary.ticks);
  EXPECT_EQ(mc.at("dropped"), 50);  // ticks 1.00 .. 1.49
  EXPECT_EQ(mc.at("delivered"), r.summary.ticks - 50);
  EXPECT_FALSE(r.summary.collided);
  EXPECT_GE(r.summary.min_h_true, 0);

  const int a = Row(r.log, 1.0), b = Row(r.log, 1.49);
  EXPECT_NEAR(Col(r.log, a, "obs0_meas_age"), 0.01, 1e-9);  // the last accepted measurement is from 0.99
  EXPECT_NEAR(Col(r.log, b, "obs0_meas_age"), 0.50, 1e-9);
  EXPECT_NEAR(Col(r.log, b + 1, "obs0_meas_age"), 0.0, 1e-12);  // a measurement at 1.5 again
  for (int i = a; i <= b; ++i) {
    EXPECT_GT(Col(r.log, i, "obs0_est_std"), Col(r.log, i - 1, "obs0_est_std")) << "t = " << r.log.at(i, 0);
  }
  EXPECT_GT(Col(r.log, b, "obs0_est_std"), 1.5 * Col(r.log, a - 1, "obs0_est_std"));
  EXPECT_LT(Col(r.log, b + 1, "obs0_est_std"), Col(r.log, b, "obs0_est_std"));  // the update shrinks it again
  // Coasting follows the (constant-velocity) obstacle: the estimate at the
  // end of the gap is as close as the noise allows.
  const Eigen::Vector2d est(Col(r.log, b, "obs0_est_x"), Col(r.log, b, "obs0_est_y"));
  const Eigen::Vector2d truth(5.0 - 4.0 * (1.49 + s.dt), 0.0);  // predicted one tick ahead
  EXPECT_LT((est - truth).norm(), 3 * Col(r.log, b, "obs0_est_std"));

  // psi_D: the controller's inputs, re-evaluated with the scenario's options.
  PairOptions opt;
  opt.params = s.controller.params;
  opt.dhdt = s.controller.dhdt;
  opt.danger = s.controller.danger;
  opt.inflation = s.controller.inflation;
  double last_offset = 0;
  for (int i = a; i <= b; ++i) {
    const ControllerInput& in = r.inputs[i];
    PrimitiveState robot;
    robot.X_WR = Pose(in.p_robot, Eigen::Matrix3d::Identity());
    robot.v_WR = in.v_robot;
    const ObstacleState& o = in.obstacles[0];
    const PairBarrier pb = EvaluatePair(s.robot.shapes[0], robot, s.obstacles[0].shapes[0], o, opt);
    ASSERT_EQ(pb.status, PairStatus::kOk);
    const Eigen::Vector3d e = pb.p_D - o.X_WO.translation();
    EXPECT_NEAR(e.dot(o.Sigma_p.llt().solve(e)), s.controller.params.k * s.controller.params.k, 1e-6);
    EXPECT_GT(e.norm(), last_offset) << "t = " << r.log.at(i, 0);
    last_offset = e.norm();
  }
}

TEST(Faults, TenSigmaOutliersAreRejectedByTheGate) {
  // 5 % of the measurements displaced by 10 sigma (5 m). With the gate at the
  // 99.9 % chi-square quantile of the 3-dof innovation (16.27; z is exact, so
  // a normal measurement's NIS is chi-square with 2 dof) they are rejected and the
  // estimate stays as good as without outliers; without the gate it is not.
  const std::vector<std::string> faults = {"sensor.outlier_probability=0.05", "sensor.outlier_sigma=10",
                                           "duration=3.0"};
  std::vector<std::string> gated = faults;
  gated.push_back("estimator.gate_chi2=16.27");
  const RunResult clean = RunScenario(Load("circles_noise_aware", {"duration=3.0", "estimator.gate_chi2=16.27"}));
  const RunResult g = RunScenario(Load("circles_noise_aware", gated));
  const RunResult u = RunScenario(Load("circles_noise_aware", faults));
  const auto& mc = g.summary.measurement_counts;
  ASSERT_GT(mc.at("outliers"), 5);
  EXPECT_EQ(mc.at("rejected_outlier"), mc.at("outliers")) << "every outlier rejected, no good measurement";
  EXPECT_EQ(clean.summary.measurement_counts.at("rejected_outlier"), 0);
  EXPECT_EQ(u.summary.measurement_counts.at("rejected_outlier"), 0);
  EXPECT_EQ(u.summary.measurement_counts.at("outliers"), mc.at("outliers"));  // the same faults
  // The estimate's RMS error after the start-up transient (t >= 0.5 s).
  const Scenario s = Load("circles_noise_aware");
  auto rms = [&](const RunResult& r) {
    double sum = 0;
    int n = 0;
    for (int i = Row(r.log, 0.5); i < r.log.rows(); ++i) {
      const double t = r.log.at(i, 0);
      const Eigen::Vector3d truth = Evaluate(s.obstacles[0].motion, t + s.dt).X_WO.translation();  // predicted one tick ahead
      const Eigen::Vector3d est(Col(r.log, i, "obs0_est_x"), Col(r.log, i, "obs0_est_y"), Col(r.log, i, "obs0_est_z"));
      sum += (est - truth).squaredNorm();
      ++n;
    }
    return std::sqrt(sum / n);
  };
  EXPECT_LT(rms(g), 1.05 * rms(clean));
  EXPECT_GT(rms(u), 1.2 * rms(g));
  EXPECT_FALSE(g.summary.collided);
  EXPECT_GE(g.summary.min_h_true, 0);
}

TEST(Faults, MeasurementsDelayedUpToTwoTicksAreFusedAtTheirTimeStamps) {
  // A measurement taken at t arrives at t + d dt stamped t; the filter fuses
  // it at t and predicts to the control time, so the estimate's error grows
  // only by the extra prediction, and the run stays safe.
  const Scenario base = Load("circles_noise_aware");
  const RunResult r0 = RunScenario(base);
  for (int d : {1, 2}) {
    const RunResult r = RunScenario(Load("circles_noise_aware", {"sensor.delay_ticks=" + std::to_string(d)}));
    const auto& mc = r.summary.measurement_counts;
    EXPECT_EQ(mc.at("taken"), r.summary.ticks);
    EXPECT_EQ(mc.at("delivered"), r.summary.ticks - d) << "the last d are still in flight at the end";
    EXPECT_EQ(mc.at("accepted"), mc.at("delivered"));
    // The first d ticks have no estimate; then the age of the last measurement is d dt.
    for (int i = 0; i < d; ++i) EXPECT_EQ(Col(r.log, i, "obs0_meas_age"), -1.0);
    for (int i = d + 1; i < r.log.rows(); ++i) EXPECT_NEAR(Col(r.log, i, "obs0_meas_age"), d * base.dt, 1e-9);
    EXPECT_FALSE(r.summary.collided) << "delay " << d;
    EXPECT_GE(r.summary.min_h_true, 0) << "delay " << d;
    EXPECT_LT(r.summary.max_position_error, 1.5 * r0.summary.max_position_error) << "delay " << d;
    ExpectBoundedCommands(r, base);
  }
}

TEST(Faults, UnescapableObstacleUsesTheRelaxationLogsItAndStaysBounded) {
  // The rectangle at -30 m/s against |u| <= 1: the TVCBF-QP becomes
  // infeasible; the slack relaxation is solved instead, the log says
  // `relaxed` with the slack at exactly those ticks, and every command stays
  // finite and inside U.
  const Scenario s = Load("rectangle_fast_plain", {"obstacles.0.motion.velocity=[-30, 0, 0]", "duration=2.0"});
  const RunResult r = RunScenario(s);
  ASSERT_GT(r.summary.status_counts.count("relaxed"), 0u);
  const int relaxed = r.summary.status_counts.at("relaxed");
  EXPECT_GT(relaxed, 5);
  EXPECT_GT(r.summary.max_slack, 0);
  const int slack = r.log.column("max_slack");
  int logged = 0;
  for (int i = 0; i < r.log.rows(); ++i) {
    const bool is_relaxed = r.log.status[i] == "relaxed";
    logged += is_relaxed;
    EXPECT_EQ(is_relaxed, r.log.at(i, slack) > 0) << "row " << i;
    if (is_relaxed) {
      EXPECT_EQ(r.log.qp_status[i], "solved") << "the relaxation solved";
    }
    EXPECT_NE(r.log.status[i], "fallback") << "row " << i;
  }
  EXPECT_EQ(logged, relaxed);
  ExpectBoundedCommands(r, s);
  // Escaping as hard as U allows: while relaxed, the robot flees at full speed on some axis.
  const int ux = r.log.column("u_x"), uy = r.log.column("u_y");
  for (int i = 0; i < r.log.rows(); ++i) {
    if (r.log.status[i] != "relaxed") continue;
    EXPECT_NEAR(std::max(std::abs(r.log.at(i, ux)), std::abs(r.log.at(i, uy))), 1.0, 1e-6) << "row " << i;
  }
}

TEST(Faults, ArmCoastsThroughADropoutAndRejectsOutliers) {
  // The FR3 board from above with a 0.5 s motion-capture dropout while the
  // board approaches, 2 % outliers of 10 sigma, the gate on (the 99.9 %
  // quantile of the pose innovation's chi-square with 6 dof, 22.46) and a 2-tick
  // delay: the EKF coasts (covariance grows), outliers are rejected, the arm
  // is not struck and the commands stay finite.
  const Scenario s = Load("fr3_board_top", {"sensor.dropouts=[[1.0, 1.5]]", "sensor.outlier_probability=0.02",
                                            "sensor.outlier_sigma=10", "estimator.gate_chi2=22.46",
                                            "sensor.delay_ticks=2"});
  const RunResult r = RunScenario(s);
  const auto& mc = r.summary.measurement_counts;
  EXPECT_EQ(mc.at("dropped"), 100 * s.obstacles.size());  // 200 Hz for 0.5 s
  ASSERT_GT(mc.at("outliers"), 5);
  // Every outlier is rejected. Normal measurements are rejected too where the
  // board stops abruptly (3.67 s), which the constant-velocity model does not
  // predict; the growing covariance readmits them within a few ticks.
  EXPECT_GE(mc.at("rejected_outlier"), mc.at("outliers"));
  EXPECT_LE(mc.at("rejected_outlier"), mc.at("outliers") + 0.02 * mc.at("delivered"));
  for (int i = 0; i < r.log.rows(); ++i) {
    const double t = r.log.at(i, 0);
    if (t >= 1.0 && t <= 1.53) continue;  // the dropout (+ the delay)
    EXPECT_LT(Col(r.log, i, "obs0_meas_age"), 0.1) << "t = " << t;
  }
  EXPECT_FALSE(r.summary.collided);
  EXPECT_EQ(r.summary.status_counts.count("fallback"), 0u);
  const int a = Row(r.log, 1.02), b = Row(r.log, 1.5);
  for (int i = a + 1; i <= b; ++i) {
    EXPECT_GT(Col(r.log, i, "obs0_est_std"), Col(r.log, i - 1, "obs0_est_std")) << "t = " << r.log.at(i, 0);
  }
  EXPECT_NEAR(Col(r.log, b, "obs0_meas_age"), 0.5 + 0.005, 1e-9);  // last accepted at 0.995 s
  for (int i = 0; i < r.log.rows(); ++i) {
    for (int j = 0; j < 7; ++j) ASSERT_TRUE(std::isfinite(Col(r.log, i, "u" + std::to_string(j)))) << "row " << i;
  }
}

}  // namespace
}  // namespace tvcbf::sim
