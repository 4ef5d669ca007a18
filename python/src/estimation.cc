// Obstacle estimators: CvKalmanFilter and PoseEkf (tvcbf/estimation/*.h).

#include <limits>

#include "common.h"
#include "tvcbf/common/format.h"
#include "tvcbf/estimation/cv_kalman.h"
#include "tvcbf/estimation/pose_ekf.h"

namespace tvcbf::python {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string StatusName(MeasurementStatus s) { return std::string(MeasurementStatusName(s)); }

/// An optional matrix argument: None keeps the default.
void SetMat3(Eigen::Matrix3d& target, py::handle v, const std::string& field) {
  if (!v.is_none()) target = ToMat3(v, field);
}

}  // namespace

void BindEstimation(py::module_& m) {
  // ---------------------------------------------------------------- CvKalmanFilter
  py::class_<CvKalmanSettings> cvs(m, "CvKalmanSettings", R"doc(
Settings of CvKalmanFilter (constant-velocity Kalman filter on [p; v]):
measurement_covariance R (m^2), process_noise_density q (m^2/s^3),
initial_velocity_std (m/s), gate_chi2 (Mahalanobis gate, 3 dof; inf: off).
Validated by CvKalmanFilter(...) (ValueError naming "cv_kalman.<field>").
)doc");
  cvs.def(py::init([](ArrayLike R, ArrayLike q, double initial_velocity_std, double gate_chi2) {
            CvKalmanSettings s;
            SetMat3(s.measurement_covariance, R, "measurement_covariance");
            SetMat3(s.process_noise_density, q, "process_noise_density");
            s.initial_velocity_std = initial_velocity_std;
            s.gate_chi2 = gate_chi2;
            return s;
          }),
          py::arg("measurement_covariance") = py::none(), py::arg("process_noise_density") = py::none(),
          py::arg("initial_velocity_std") = estimation_defaults::kInitialVelocityStd, py::arg("gate_chi2") = kInf,
          []() {
            namespace d = estimation_defaults;
            static const std::string doc = "CvKalmanSettings(measurement_covariance=" + FormatNumber(d::kPositionMeasurementStd) +
                                           "^2 I, process_noise_density=" + FormatNumber(d::kProcessNoise) +
                                           " I, initial_velocity_std=" + FormatNumber(d::kInitialVelocityStd) +
                                           ", gate_chi2=inf): the defaults of tvcbf/estimation/defaults.h, as the "
                                           "scenario files'.";
            return doc.c_str();
          }());
  EigenProperty(cvs, "measurement_covariance", &CvKalmanSettings::measurement_covariance, "measurement_covariance",
                "R (3, 3), m^2, symmetric positive definite.");
  EigenProperty(cvs, "process_noise_density", &CvKalmanSettings::process_noise_density, "process_noise_density",
                "q (3, 3), m^2/s^3, symmetric positive semidefinite.");
  cvs.def_readwrite("initial_velocity_std", &CvKalmanSettings::initial_velocity_std, "m/s, > 0.");
  cvs.def_readwrite("gate_chi2", &CvKalmanSettings::gate_chi2, "Outlier gate on the NIS (> 0; inf disables).");
  Copyable(cvs);

  py::class_<CvKalmanEstimate> cve(m, "CvKalmanEstimate", "Mean [p; v] and covariance (6, 6) at one time.");
  cve.def_readonly("time", &CvKalmanEstimate::time, "Time of the estimate (s).");
  cve.def_property_readonly(
      "mean", [](const CvKalmanEstimate& e) -> Vector6d { return e.mean; }, "[p (m); v (m/s)] (6,).");
  cve.def_property_readonly(
      "covariance", [](const CvKalmanEstimate& e) -> Matrix6d { return e.covariance; }, "Covariance of [p; v] (6, 6).");
  cve.def_property_readonly("position", &CvKalmanEstimate::position, "p (3,).");
  cve.def_property_readonly("velocity", &CvKalmanEstimate::velocity, "v (3,).");
  cve.def_property_readonly("position_covariance", &CvKalmanEstimate::position_covariance, "(3, 3).");
  cve.def_property_readonly("velocity_covariance", &CvKalmanEstimate::velocity_covariance, "(3, 3).");
  Copyable(cve);

  py::class_<CvKalmanFilter> cv(m, "CvKalmanFilter", R"doc(
Constant-velocity Kalman filter for an obstacle position (state [p; v]).
Per-tick calls never raise for bad values: they return a status string
("accepted", "rejected_outlier", "rejected_invalid", "rejected_out_of_order")
or False and leave the filter unchanged. Wrong array sizes raise ValueError.
)doc");
  cv.def(py::init<const CvKalmanSettings&>(), py::arg("settings") = CvKalmanSettings{},
         "CvKalmanFilter(settings=CvKalmanSettings()); bad settings raise ValueError naming the field.");
  cv.def_property_readonly(
      "settings", [](const CvKalmanFilter& f) { return f.settings(); }, "The settings (a copy).");
  cv.def("reset", &CvKalmanFilter::Reset, "Forget the state (uninitialised).");
  cv.def(
      "initialize",
      [](CvKalmanFilter& f, double t, ArrayLike z, ArrayLike v0) {
        const Eigen::Vector3d zz = ToVec3(z, "z");
        return StatusName(v0.is_none() ? f.Initialize(t, zz) : f.Initialize(t, zz, ToVec3(v0, "v0")));
      },
      py::arg("t"), py::arg("z"), py::arg("v0") = py::none(),
      "(Re)initialise from a position z at time t (velocity v0, default 0). Returns the status.");
  cv.def("predict", &CvKalmanFilter::Predict, py::arg("t"),
         "Propagate to t >= time; False (filter unchanged) if uninitialised, t < time or not finite.");
  cv.def(
      "update", [](CvKalmanFilter& f, double t, ArrayLike z) { return StatusName(f.Update(t, ToVec3(z, "z"))); },
      py::arg("t"), py::arg("z"),
      "Process a position measurement z (3,) taken at t: predict, gate, update. Returns the status.");
  cv.def("predict_at", &CvKalmanFilter::PredictAt, py::arg("t"),
         "The estimate predict(t) would give (CvKalmanEstimate), without changing the filter; None where predict "
         "would fail.");
  cv.def_property_readonly("initialized", &CvKalmanFilter::initialized, "Whether the filter holds a state.");
  cv.def_property_readonly(
      "estimate", [](const CvKalmanFilter& f) { return f.estimate(); }, "The current CvKalmanEstimate (a copy).");
  cv.def_property_readonly("time", &CvKalmanFilter::time, "Time of the estimate (s).");
  cv.def_property_readonly(
      "mean", [](const CvKalmanFilter& f) -> Vector6d { return f.mean(); }, "[p; v] (6,).");
  cv.def_property_readonly(
      "covariance", [](const CvKalmanFilter& f) -> Matrix6d { return f.covariance(); }, "(6, 6).");
  cv.def_property_readonly("position", &CvKalmanFilter::position, "p (3,).");
  cv.def_property_readonly("velocity", &CvKalmanFilter::velocity, "v (3,).");
  cv.def_property_readonly("position_covariance", &CvKalmanFilter::position_covariance, "(3, 3).");
  cv.def_property_readonly("last_nis", &CvKalmanFilter::last_nis,
                           "NIS of the last measurement that reached the gate; NaN if none.");
  Copyable(cv);

  // ---------------------------------------------------------------- PoseEkf
  py::class_<PoseEkfSettings> pes(m, "PoseEkfSettings", R"doc(
Settings of PoseEkf (quaternion error-state EKF on pose and twist): measurement
covariances of position (m^2) and orientation (world-frame small rotation,
rad^2), white linear / angular acceleration densities, initial velocity and
angular velocity standard deviations, and the 6-dof gate (inf: off).
Validated by PoseEkf(...) (ValueError naming "pose_ekf.<field>").
)doc");
  pes.def(py::init([](ArrayLike Rp, ArrayLike Rr, ArrayLike qa, ArrayLike qw, double sv, double sw, double gate) {
            PoseEkfSettings s;
            SetMat3(s.position_measurement_covariance, Rp, "position_measurement_covariance");
            SetMat3(s.rotation_measurement_covariance, Rr, "rotation_measurement_covariance");
            SetMat3(s.acceleration_noise_density, qa, "acceleration_noise_density");
            SetMat3(s.angular_acceleration_noise_density, qw, "angular_acceleration_noise_density");
            s.initial_velocity_std = sv;
            s.initial_angular_velocity_std = sw;
            s.gate_chi2 = gate;
            return s;
          }),
          py::arg("position_measurement_covariance") = py::none(),
          py::arg("rotation_measurement_covariance") = py::none(), py::arg("acceleration_noise_density") = py::none(),
          py::arg("angular_acceleration_noise_density") = py::none(), py::arg("initial_velocity_std") = estimation_defaults::kInitialVelocityStd,
          py::arg("initial_angular_velocity_std") = estimation_defaults::kInitialAngularVelocityStd,
          py::arg("gate_chi2") = kInf,
          []() {
            namespace d = estimation_defaults;
            static const std::string doc =
                "PoseEkfSettings(position_measurement_covariance=" + FormatNumber(d::kPositionMeasurementStd) +
                "^2 I, rotation_measurement_covariance=" + FormatNumber(d::kRotationMeasurementStd) +
                "^2 I, acceleration_noise_density=" + FormatNumber(d::kProcessNoise) +
                " I, angular_acceleration_noise_density=" + FormatNumber(d::kAngularProcessNoise) +
                " I, initial_velocity_std=" + FormatNumber(d::kInitialVelocityStd) +
                ", initial_angular_velocity_std=" + FormatNumber(d::kInitialAngularVelocityStd) +
                ", gate_chi2=inf): the defaults of tvcbf/estimation/defaults.h.";
            return doc.c_str();
          }());
  EigenProperty(pes, "position_measurement_covariance", &PoseEkfSettings::position_measurement_covariance,
                "position_measurement_covariance", "R_p (3, 3), m^2.");
  EigenProperty(pes, "rotation_measurement_covariance", &PoseEkfSettings::rotation_measurement_covariance,
                "rotation_measurement_covariance", "R_r (3, 3), rad^2.");
  EigenProperty(pes, "acceleration_noise_density", &PoseEkfSettings::acceleration_noise_density,
                "acceleration_noise_density", "q_a (3, 3), m^2/s^3.");
  EigenProperty(pes, "angular_acceleration_noise_density", &PoseEkfSettings::angular_acceleration_noise_density,
                "angular_acceleration_noise_density", "q_w (3, 3), rad^2/s^3.");
  pes.def_readwrite("initial_velocity_std", &PoseEkfSettings::initial_velocity_std, "m/s, > 0.");
  pes.def_readwrite("initial_angular_velocity_std", &PoseEkfSettings::initial_angular_velocity_std, "rad/s, > 0.");
  pes.def_readwrite("gate_chi2", &PoseEkfSettings::gate_chi2, "Outlier gate (6 dof; > 0, inf disables).");
  Copyable(pes);

  py::class_<PoseEstimate> pe(m, "PoseEstimate", R"doc(
Mean and covariance of an obstacle's pose and twist at one time. The
covariance (12, 12) is of the error state [dp, dv, dtheta, dw] (dtheta in the
world frame).
)doc");
  pe.def_readonly("time", &PoseEstimate::time, "Time of the estimate (s).");
  pe.def_property_readonly(
      "position", [](const PoseEstimate& e) -> Eigen::Vector3d { return e.position; }, "p_WO (3,), m.");
  pe.def_property_readonly(
      "velocity", [](const PoseEstimate& e) -> Eigen::Vector3d { return e.velocity; }, "v_WO (3,), m/s.");
  pe.def_property_readonly(
      "quaternion", [](const PoseEstimate& e) -> Eigen::Vector4d { return e.quaternion; },
      "R_WO as [w, x, y, z], unit, w >= 0.");
  pe.def_property_readonly(
      "angular_velocity", [](const PoseEstimate& e) -> Eigen::Vector3d { return e.angular_velocity; },
      "w_WO (3,), world frame, rad/s.");
  pe.def_property_readonly(
      "covariance", [](const PoseEstimate& e) -> Matrix12d { return e.covariance; }, "(12, 12).");
  pe.def_property_readonly("rotation", &PoseEstimate::rotation, "R_WO (3, 3).");
  pe.def_property_readonly("pose", &PoseEstimate::pose, "The mean pose X_WO.");
  pe.def_property_readonly("body_angular_velocity", &PoseEstimate::body_angular_velocity, "R^T w (3,).");
  pe.def_property_readonly("position_covariance", &PoseEstimate::position_covariance, "(3, 3).");
  pe.def_property_readonly("velocity_covariance", &PoseEstimate::velocity_covariance, "(3, 3).");
  pe.def_property_readonly("rotation_covariance", &PoseEstimate::rotation_covariance, "(3, 3).");
  pe.def_property_readonly("angular_velocity_covariance", &PoseEstimate::angular_velocity_covariance, "(3, 3).");
  pe.def_property_readonly("pose_covariance", &PoseEstimate::pose_covariance, "Covariance of [dp; dtheta] (6, 6).");
  Copyable(pe);

  py::class_<PoseEkf> ekf(m, "PoseEkf", R"doc(
Quaternion error-state EKF for an obstacle's full pose and twist from pose
measurements (position + quaternion [w, x, y, z]). Per-tick calls return a
status string ("accepted", "rejected_outlier", "rejected_invalid",
"rejected_out_of_order") or False and never raise for bad values; wrong array
sizes raise ValueError.
)doc");
  ekf.def(py::init<const PoseEkfSettings&>(), py::arg("settings") = PoseEkfSettings{},
          "PoseEkf(settings=PoseEkfSettings()); bad settings raise ValueError naming the field.");
  ekf.def_property_readonly(
      "settings", [](const PoseEkf& f) { return f.settings(); }, "The settings (a copy).");
  ekf.def("reset", &PoseEkf::Reset, "Forget the state (uninitialised).");
  ekf.def(
      "initialize",
      [](PoseEkf& f, double t, ArrayLike z_p, ArrayLike z_q, ArrayLike v0, ArrayLike w0) {
        const Eigen::Vector3d p = ToVec3(z_p, "z_p");
        const Eigen::Vector4d q = ToVec4(z_q, "z_q");
        if (v0.is_none() && w0.is_none()) return StatusName(f.Initialize(t, p, q));
        const Eigen::Vector3d v = v0.is_none() ? Eigen::Vector3d::Zero() : ToVec3(v0, "v0");
        const Eigen::Vector3d w = w0.is_none() ? Eigen::Vector3d::Zero() : ToVec3(w0, "w0");
        return StatusName(f.Initialize(t, p, q, v, w));
      },
      py::arg("t"), py::arg("z_p"), py::arg("z_q"), py::arg("v0") = py::none(), py::arg("w0") = py::none(),
      "(Re)initialise from a pose measurement (z_p (3,), z_q [w, x, y, z]) at t, with velocity v0 and angular "
      "velocity w0 (default 0). Returns the status.");
  ekf.def("predict", &PoseEkf::Predict, py::arg("t"),
          "Propagate to t >= time; False (filter unchanged) if uninitialised, t < time or not finite.");
  ekf.def(
      "update",
      [](PoseEkf& f, double t, ArrayLike z_p, ArrayLike z_q) {
        return StatusName(f.Update(t, ToVec3(z_p, "z_p"), ToVec4(z_q, "z_q")));
      },
      py::arg("t"), py::arg("z_p"), py::arg("z_q"),
      "Process a pose measurement taken at t: predict, gate, update. Returns the status.");
  ekf.def("predict_at", &PoseEkf::PredictAt, py::arg("t"),
          "The PoseEstimate predict(t) would give, without changing the filter; None where predict would fail.");
  ekf.def_property_readonly("initialized", &PoseEkf::initialized, "Whether the filter holds a state.");
  ekf.def_property_readonly(
      "estimate", [](const PoseEkf& f) { return f.estimate(); }, "The current PoseEstimate (a copy).");
  ekf.def_property_readonly("time", &PoseEkf::time, "Time of the estimate (s).");
  ekf.def_property_readonly(
      "covariance", [](const PoseEkf& f) -> Matrix12d { return f.covariance(); }, "(12, 12).");
  ekf.def_property_readonly(
      "position", [](const PoseEkf& f) -> Eigen::Vector3d { return f.position(); }, "(3,).");
  ekf.def_property_readonly(
      "velocity", [](const PoseEkf& f) -> Eigen::Vector3d { return f.velocity(); }, "(3,).");
  ekf.def_property_readonly(
      "quaternion", [](const PoseEkf& f) -> Eigen::Vector4d { return f.quaternion(); }, "[w, x, y, z].");
  ekf.def_property_readonly(
      "angular_velocity", [](const PoseEkf& f) -> Eigen::Vector3d { return f.angular_velocity(); },
      "World frame (3,).");
  ekf.def_property_readonly("pose", &PoseEkf::pose, "The mean pose.");
  ekf.def_property_readonly("position_covariance", &PoseEkf::position_covariance, "(3, 3).");
  ekf.def_property_readonly("last_nis", &PoseEkf::last_nis,
                            "NIS (6 dof) of the last measurement that reached the gate; NaN if none.");
  Copyable(ekf);
}

}  // namespace tvcbf::python
