#include "tvcbf/estimation/pose_ekf.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tvcbf/estimation/covariance_check.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {
namespace {

// ------------------------------------------------------------ settings validation
// (Same checks and message format as cv_kalman.cc, prefix "pose_ekf.".)
// Covariance settings: the shared check (tvcbf/estimation/covariance_check.h).
Eigen::Matrix3d ValidateSymmetric(std::string_view field, const Eigen::Matrix3d& M, bool definite) {
  return internal::ValidateCovariance("pose_ekf", field, M, definite);
}

// ------------------------------------------------------------ SO(3) helpers
Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d K;
  K << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return K;
}

// sin(y) / y, exact at 0 (sin is correctly rounded near 0, so no series needed).
double Sinc(double y) { return y == 0 ? 1.0 : std::sin(y) / y; }

// (1 - cos y) / y^2: Taylor series below |y| = 1 (ten terms, truncation
// below 1e-18; no sin call, which the prediction's quadrature would make
// sixteen times), else sinc(y/2)^2 / 2 (stable for all y).
double Phi1(double y) {
  if (std::abs(y) < 1.0) {
    // sum_k (-1)^k y^2k / (2k + 2)!, k = 0..9.
    constexpr double c[] = {1.0 / 2,           -1.0 / 24,          1.0 / 720,          -1.0 / 40320,
                            1.0 / 3628800,     -1.0 / 479001600,   1.0 / 87178291200,  -1.0 / 20922789888000,
                            1.0 / 6402373705728000, -1.0 / 2432902008176640000.0};
    const double y2 = y * y;
    double r = c[9];
    for (int k = 8; k >= 0; --k) r = c[k] + y2 * r;
    return r;
  }
  const double s = Sinc(0.5 * y);
  return 0.5 * s * s;
}

// (y - sin y) / y^3: Taylor series below |y| = 1 (ten terms, truncation below
// 1e-19), the closed form (relative error < 1e-15) above.
double Phi2(double y) {
  const double y2 = y * y;
  if (std::abs(y) < 1.0) {
    // sum_k (-1)^k y^2k / (2k + 3)!, k = 0..9.
    constexpr double c[] = {1.0 / 6,
                            -1.0 / 120,
                            1.0 / 5040,
                            -1.0 / 362880,
                            1.0 / 39916800,
                            -1.0 / 6227020800,
                            1.0 / 1307674368000,
                            -1.0 / 355687428096000,
                            1.0 / 121645100408832000.0,
                            -1.0 / 51090942171709440000.0};
    double r = c[9];
    for (int k = 8; k >= 0; --k) r = c[k] + y2 * r;
    return r;
  }
  return (y - std::sin(y)) / (y2 * y);
}

// Canonical sign (w >= 0) of a unit quaternion. Negation is exact, so q and -q
// map to bitwise the same quaternion (w == 0 exactly: sign of the first
// non-zero of x, y, z).
Eigen::Quaterniond Canonical(const Eigen::Quaterniond& q) {
  bool flip = q.w() < 0;
  if (q.w() == 0) flip = q.x() < 0 || (q.x() == 0 && (q.y() < 0 || (q.y() == 0 && q.z() < 0)));
  return flip ? Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

Eigen::Vector4d Wxyz(const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()); }
Eigen::Quaterniond FromWxyz(const Eigen::Vector4d& v) { return Eigen::Quaterniond(v[0], v[1], v[2], v[3]); }

// Normalises a measured quaternion (sign made canonical); false if it is not
// finite or its norm is not a positive finite number above 1e-12 (as
// Pose::FromPositionQuaternion).
bool NormalizedMeasurement(const Eigen::Vector4d& wxyz, Eigen::Quaterniond& out) {
  if (!wxyz.allFinite()) return false;
  const double norm = wxyz.norm();
  if (!std::isfinite(norm) || !(norm > 1e-12)) return false;
  out = Canonical(Eigen::Quaterniond(wxyz[0] / norm, wxyz[1] / norm, wxyz[2] / norm, wxyz[3] / norm));
  return true;
}

// Gauss-Legendre, 8 points on [-1, 1] (nodes +-x_i, weights w_i).
constexpr std::array<double, 4> kGlNodes = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                            0.9602898564975363};
constexpr std::array<double, 4> kGlWeights = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                              0.1012285362903763};

void Symmetrize(Matrix12d& P) {
  // (P + P^T) / 2 in place, element by element (the same values).
  for (int j = 0; j < 12; ++j) {
    for (int i = j + 1; i < 12; ++i) P(i, j) = P(j, i) = 0.5 * (P(i, j) + P(j, i));
  }
}

}  // namespace

Matrix6d PoseEstimate::pose_covariance() const {
  Matrix6d C;
  C.topLeftCorner<3, 3>() = covariance.block<3, 3>(0, 0);
  C.topRightCorner<3, 3>() = covariance.block<3, 3>(0, 6);
  C.bottomLeftCorner<3, 3>() = covariance.block<3, 3>(6, 0);
  C.bottomRightCorner<3, 3>() = covariance.block<3, 3>(6, 6);
  return C;
}

namespace internal {

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d K = Hat(phi);
  return Eigen::Matrix3d::Identity() + Phi1(theta) * K + Phi2(theta) * (K * K);
}

Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const double half = 0.5 * theta;
  const Eigen::Vector3d xyz = (0.5 * Sinc(half)) * phi;  // sin(theta/2) phi / theta
  return Eigen::Quaterniond(std::cos(half), xyz.x(), xyz.y(), xyz.z()).normalized();
}

Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = Canonical(q_in);  // w >= 0: angle in [0, pi]
  const Eigen::Vector3d xyz = q.vec();
  const double n = xyz.norm();
  // angle = 2 atan2(n, w), phi = angle * xyz / n; atan2(n, w) / n -> 1 / w as n -> 0.
  const double factor = n > 0 ? 2.0 * std::atan2(n, q.w()) / n : 2.0 / q.w();
  return factor * xyz;
}

void RotationalTransition(const Eigen::Vector3d& w, double dt, const Eigen::Matrix3d& q_w, Eigen::Matrix3d& F_thth,
                          Eigen::Matrix3d& F_thw, Eigen::Matrix3d& Q_thth, Eigen::Matrix3d& Q_thw) {
  // Linearised error dynamics e' = A e + G alpha on e = [dtheta; dw] with
  // A = [[W, I], [0, 0]], W = [w]x, G = [0; I]:
  //   Phi(s) = [[Exp(w s), Gamma(s)], [0, I]],  Gamma(s) = int_0^s Exp(w u) du
  //          = s I + s^2 phi1(|w| s) W + s^3 phi2(|w| s) W^2 =: sum_i f_i(s) M_i,
  // M = {I, W, W^2}. Q = int_0^dt Phi(dt - s) G q G^T Phi(dt - s)^T ds gives
  //   Q_thth = sum_ij c_ij M_i q M_j^T, c_ij = int_0^dt f_i f_j,
  //   Q_thw  = sum_i g_i M_i q,         g_i  = int_0^dt f_i,
  //   Q_ww   = dt q.
  const double omega = w.norm();
  const double x = omega * dt;
  const Eigen::Matrix3d W = Hat(w);
  const Eigen::Matrix3d W2 = W * W;
  F_thth = ExpSO3(dt * w);
  F_thw = dt * Eigen::Matrix3d::Identity() + (dt * dt * Phi1(x)) * W + (dt * dt * dt * Phi2(x)) * W2;

  double c00, c01, c02, c11, c12, c22, g0, g1, g2;
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  c00 = dt3 / 3.0;
  g0 = dt2 / 2.0;
  if (x <= 1.0) {
    // Gauss-Legendre (8 points) on [0, dt]: the integrands are entire
    // functions of s; for |w| dt <= 1 the rule's error is below 1e-17
    // relative. Also covers w = 0 exactly.
    c01 = c02 = c11 = c12 = c22 = g1 = g2 = 0;
    for (int i = 0; i < 4; ++i) {
      for (int sign = -1; sign <= 1; sign += 2) {
        const double s = 0.5 * dt * (1.0 + sign * kGlNodes[i]);
        const double wt = 0.5 * dt * kGlWeights[i];
        const double f0 = s;
        const double f1 = s * s * Phi1(omega * s);
        const double f2 = s * s * s * Phi2(omega * s);
        c01 += wt * f0 * f1;
        c02 += wt * f0 * f2;
        c11 += wt * f1 * f1;
        c12 += wt * f1 * f2;
        c22 += wt * f2 * f2;
        g1 += wt * f1;
        g2 += wt * f2;
      }
    }
  } else {
    // Closed forms in the axis frame (K = W / omega): Gamma(s) = s P_par +
    // alpha(s) P_perp + beta(s) K, alpha = sin(omega s) / omega, beta =
    // (1 - cos(omega s)) / omega; hence f1 = beta / omega, f2 = (s - alpha) / omega^2.
    const double sx = std::sin(x), cx = std::cos(x), s2x = std::sin(2 * x);
    const double o2 = omega * omega, o3 = o2 * omega, o4 = o2 * o2;
    const double I_ss = dt3 / 3.0;
    const double I_sa = (sx - x * cx) / o3;                       // int s alpha
    const double I_sb = (0.5 * x * x + 1.0 - cx - x * sx) / o3;   // int s beta
    const double I_aa = (2.0 * x - s2x) / (4.0 * o3);             // int alpha^2
    const double I_ab = (1.0 - cx) * (1.0 - cx) / (2.0 * o3);     // int alpha beta
    const double I_bb = (6.0 * x - 8.0 * sx + s2x) / (4.0 * o3);  // int beta^2
    const double J_a = (1.0 - cx) / o2;                           // int alpha
    const double J_b = (x - sx) / o2;                             // int beta
    c01 = I_sb / omega;
    c02 = (I_ss - I_sa) / o2;
    c11 = I_bb / o2;
    c12 = (I_sb - I_ab) / o3;
    c22 = (I_ss - 2.0 * I_sa + I_aa) / o4;
    g1 = J_b / omega;
    g2 = (0.5 * dt2 - J_a) / o2;
  }
  const Eigen::Matrix3d Wq = W * q_w, W2q = W2 * q_w;
  // M_i q M_j^T with W^T = -W, (W^2)^T = W^2.
  const Eigen::Matrix3d WqWt = -(Wq * W), W2qW2 = W2q * W2, WqW2 = Wq * W2;
  Q_thth = c00 * q_w + c01 * (Wq + Wq.transpose()) + c02 * (W2q + W2q.transpose()) + c11 * WqWt +
           c12 * (WqW2 + WqW2.transpose()) + c22 * W2qW2;
  Q_thth = (0.5 * (Q_thth + Q_thth.transpose())).eval();
  Q_thw = g0 * q_w + g1 * Wq + g2 * W2q;
}

void PredictPose(const PoseEstimate& in, double dt, const Eigen::Matrix3d& q_a, const Eigen::Matrix3d& q_w,
                 PoseEstimate& out) {
  Eigen::Matrix3d E, Gamma, Q_thth, Q_thw;
  RotationalTransition(in.angular_velocity, dt, q_w, E, Gamma, Q_thth, Q_thw);
  // M = F P (row operations), then F P F^T = M F^T (column operations), in
  // place in out.covariance (no 12 x 12 temporaries; the same values).
  Matrix12d& P = out.covariance;
  if (&out != &in) P = in.covariance;
  P.middleRows<3>(0) += dt * P.middleRows<3>(3);
  const Eigen::Matrix<double, 3, 12> rows_theta = E * P.middleRows<3>(6) + Gamma * P.middleRows<3>(9);
  P.middleRows<3>(6) = rows_theta;
  P.middleCols<3>(0) += dt * P.middleCols<3>(3);
  const Eigen::Matrix<double, 12, 3> cols_theta = P.middleCols<3>(6) * E.transpose() + P.middleCols<3>(9) * Gamma.transpose();
  P.middleCols<3>(6) = cols_theta;
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  P.block<3, 3>(0, 0) += (dt3 / 3.0) * q_a;
  P.block<3, 3>(0, 3) += (dt2 / 2.0) * q_a;
  P.block<3, 3>(3, 0) += (dt2 / 2.0) * q_a;
  P.block<3, 3>(3, 3) += dt * q_a;
  P.block<3, 3>(6, 6) += Q_thth;
  P.block<3, 3>(6, 9) += Q_thw;
  P.block<3, 3>(9, 6) += Q_thw.transpose();
  P.block<3, 3>(9, 9) += dt * q_w;
  Symmetrize(P);

  const Eigen::Quaterniond q =
      Canonical((internal::QuaternionExp(dt * in.angular_velocity) * FromWxyz(in.quaternion)).normalized());
  const Eigen::Vector3d position = in.position + dt * in.velocity;
  out.time = in.time + dt;
  out.position = position;
  out.velocity = in.velocity;
  out.quaternion = Wxyz(q);
  out.angular_velocity = in.angular_velocity;
}

}  // namespace internal

PoseEkf::PoseEkf(const PoseEkfSettings& settings) : settings_(settings) {
  settings_.position_measurement_covariance =
      ValidateSymmetric("position_measurement_covariance", settings.position_measurement_covariance, /*definite=*/true);
  settings_.rotation_measurement_covariance =
      ValidateSymmetric("rotation_measurement_covariance", settings.rotation_measurement_covariance, /*definite=*/true);
  settings_.acceleration_noise_density =
      ValidateSymmetric("acceleration_noise_density", settings.acceleration_noise_density, /*definite=*/false);
  settings_.angular_acceleration_noise_density = ValidateSymmetric(
      "angular_acceleration_noise_density", settings.angular_acceleration_noise_density, /*definite=*/false);
  internal::ValidateStd("pose_ekf", "initial_velocity_std", settings.initial_velocity_std);
  internal::ValidateStd("pose_ekf", "initial_angular_velocity_std", settings.initial_angular_velocity_std);
  internal::ValidateGate("pose_ekf", settings.gate_chi2);
}

void PoseEkf::Reset() {
  initialized_ = false;
  state_ = PoseEstimate{};
  last_nis_ = std::numeric_limits<double>::quiet_NaN();
}

MeasurementStatus PoseEkf::Initialize(double t, const Eigen::Vector3d& z_p, const Eigen::Vector4d& z_q) {
  return Initialize(t, z_p, z_q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
}

MeasurementStatus PoseEkf::Initialize(double t, const Eigen::Vector3d& z_p, const Eigen::Vector4d& z_q,
                                      const Eigen::Vector3d& v0, const Eigen::Vector3d& w0) {
  Eigen::Quaterniond q;
  if (!std::isfinite(t) || !z_p.allFinite() || !v0.allFinite() || !w0.allFinite() || !NormalizedMeasurement(z_q, q)) {
    return MeasurementStatus::kRejectedInvalid;
  }
  const double var_v = settings_.initial_velocity_std * settings_.initial_velocity_std;
  const double var_w = settings_.initial_angular_velocity_std * settings_.initial_angular_velocity_std;
  state_.time = t;
  state_.position = z_p;
  state_.velocity = v0;
  state_.quaternion = Wxyz(q);
  state_.angular_velocity = w0;
  state_.covariance.setZero();
  state_.covariance.block<3, 3>(0, 0) = settings_.position_measurement_covariance;
  state_.covariance.block<3, 3>(3, 3) = var_v * Eigen::Matrix3d::Identity();
  state_.covariance.block<3, 3>(6, 6) = settings_.rotation_measurement_covariance;
  state_.covariance.block<3, 3>(9, 9) = var_w * Eigen::Matrix3d::Identity();
  initialized_ = true;
  last_nis_ = std::numeric_limits<double>::quiet_NaN();
  return MeasurementStatus::kAccepted;
}

std::optional<PoseEstimate> PoseEkf::PredictAt(double t) const {
  if (!initialized_ || !std::isfinite(t) || !(t >= state_.time)) return std::nullopt;
  std::optional<PoseEstimate> out(std::in_place, state_);
  if (t == state_.time) return out;  // exactly the current state
  internal::PredictPose(*out, t - state_.time, settings_.acceleration_noise_density,
                        settings_.angular_acceleration_noise_density, *out);  // in place on the copy
  out->time = t;  // exactly t (state_.time + (t - state_.time) may round)
  if (!out->position.allFinite() || !out->quaternion.allFinite() || !out->covariance.allFinite()) return std::nullopt;
  return out;
}

Pose PoseMeanPrediction::pose() const {
  return Pose(position, FromWxyz(quaternion).toRotationMatrix());
}

bool PoseEkf::PredictMeanAt(double t, PoseMeanPrediction& out) const {
  if (!initialized_ || !std::isfinite(t) || !(t >= state_.time)) return false;
  PoseMeanPrediction r;
  r.time = t;
  const Matrix12d& P = state_.covariance;
  if (t == state_.time) {
    r.position = state_.position;
    r.velocity = state_.velocity;
    r.quaternion = state_.quaternion;
    r.angular_velocity = state_.angular_velocity;
    r.position_covariance = P.block<3, 3>(0, 0);
  } else {
    // internal::PredictPose's operations on the blocks it reads, in its order
    // (M = F P by rows, then M F^T by columns, + Q, symmetrised).
    const double dt = t - state_.time;
    const Eigen::Matrix3d M_pp = P.block<3, 3>(0, 0) + dt * P.block<3, 3>(3, 0);
    const Eigen::Matrix3d M_pv = P.block<3, 3>(0, 3) + dt * P.block<3, 3>(3, 3);
    Eigen::Matrix3d C = M_pp + dt * M_pv;
    const double dt3 = dt * dt * dt;
    C += (dt3 / 3.0) * settings_.acceleration_noise_density;
    for (int j = 0; j < 3; ++j) {
      for (int i = j + 1; i < 3; ++i) C(i, j) = C(j, i) = 0.5 * (C(i, j) + C(j, i));
    }
    r.position_covariance = C;
    r.position = state_.position + dt * state_.velocity;
    r.velocity = state_.velocity;
    r.quaternion = Wxyz(
        Canonical((internal::QuaternionExp(dt * state_.angular_velocity) * FromWxyz(state_.quaternion)).normalized()));
    r.angular_velocity = state_.angular_velocity;
  }
  if (!r.position.allFinite() || !r.quaternion.allFinite() || !r.position_covariance.allFinite()) return false;
  out = r;
  return true;
}

bool PoseEkf::Predict(double t) {
  const std::optional<PoseEstimate> predicted = PredictAt(t);
  if (!predicted) return false;
  state_ = *predicted;
  return true;
}

MeasurementStatus PoseEkf::Update(double t, const Eigen::Vector3d& z_p, const Eigen::Vector4d& z_q) {
  Eigen::Quaterniond q_meas;
  if (!std::isfinite(t) || !z_p.allFinite() || !NormalizedMeasurement(z_q, q_meas)) {
    return MeasurementStatus::kRejectedInvalid;
  }
  if (!initialized_) return Initialize(t, z_p, z_q);
  if (!(t >= state_.time)) return MeasurementStatus::kRejectedOutOfOrder;
  const std::optional<PoseEstimate> predicted = PredictAt(t);
  if (!predicted) return MeasurementStatus::kRejectedInvalid;  // overflow while predicting
  const Matrix12d& P = predicted->covariance;
  const Eigen::Quaterniond q_est = FromWxyz(predicted->quaternion);

  // Innovation y = [z_p - p; log(R_meas R^T)], H = [[I 0 0 0], [0 0 I 0]].
  Vector6d y;
  y.head<3>() = z_p - predicted->position;
  y.tail<3>() = internal::QuaternionLog(q_meas * q_est.conjugate());
  Matrix6d Rm = Matrix6d::Zero();
  Rm.topLeftCorner<3, 3>() = settings_.position_measurement_covariance;
  Rm.bottomRightCorner<3, 3>() = settings_.rotation_measurement_covariance;
  Eigen::Matrix<double, 12, 6> PHt;  // P H^T: the columns of dp and dtheta
  PHt.leftCols<3>() = P.middleCols<3>(0);
  PHt.rightCols<3>() = P.middleCols<3>(6);
  Matrix6d S;  // H P H^T + R
  S.topRows<3>() = PHt.middleRows<3>(0);
  S.bottomRows<3>() = PHt.middleRows<3>(6);
  S += Rm;
  S = (0.5 * (S + S.transpose())).eval();
  const Eigen::LLT<Matrix6d> llt(S);
  if (llt.info() != Eigen::Success) return MeasurementStatus::kRejectedInvalid;
  // S = L L^T: L^-1 by forward substitution (small loops; Eigen's triangular
  // solve takes its general blocked path here), S^-1 = L^-T L^-1,
  // y^T S^-1 y = |L^-1 y|^2.
  const Matrix6d L = llt.matrixL();
  Matrix6d L_inv = Matrix6d::Zero();
  for (int j = 0; j < 6; ++j) {
    L_inv(j, j) = 1 / L(j, j);
    for (int i = j + 1; i < 6; ++i) {
      double sum = 0;
      for (int k = j; k < i; ++k) sum += L(i, k) * L_inv(k, j);
      L_inv(i, j) = -sum / L(i, i);
    }
  }
  const double nis = L_inv.lazyProduct(y).squaredNorm();
  if (!std::isfinite(nis)) return MeasurementStatus::kRejectedInvalid;
  if (nis > settings_.gate_chi2) {
    last_nis_ = nis;
    return MeasurementStatus::kRejectedOutlier;
  }

  // Gain K = P H^T S^-1 (12x6).
  const Matrix6d S_inv = L_inv.transpose().lazyProduct(L_inv);
  const Eigen::Matrix<double, 12, 6> K = PHt.lazyProduct(S_inv);
  // Joseph form P+ = (I - K H) P (I - K H)^T + K R K^T, evaluated with the
  // structure of H (it selects the dp and dtheta rows/columns):
  //   A P = P - K (H P),  (A P) A^T = A P - (A P H^T) K^T,
  // so P+ = A P + (K R - A P H^T) K^T: two 12x6x12 products instead of
  // three dense 12x12x12 ones (the same expression, reassociated).
  // Coefficient-based products: at this size Eigen's blocked GEMM path costs
  // more than the arithmetic.
  Matrix12d P_new = P;
  P_new.noalias() -= K.lazyProduct(PHt.transpose());  // A P (H P = (P H^T)^T, P symmetric)
  Eigen::Matrix<double, 12, 6> B = K.lazyProduct(Rm);
  B.leftCols<3>() -= P_new.middleCols<3>(0);
  B.rightCols<3>() -= P_new.middleCols<3>(6);
  P_new.noalias() += B.lazyProduct(K.transpose());
  const Eigen::Matrix<double, 12, 1> dx = K * y;
  const Eigen::Vector3d dtheta = dx.segment<3>(6);
  // Reset: the error is re-expressed about the corrected rotation,
  // dtheta+ = log(exp(dtheta) exp(-dtheta_hat)) ~ J_l(dtheta_hat) (dtheta - dtheta_hat).
  const Eigen::Matrix3d J = internal::LeftJacobianSO3(dtheta);
  P_new.middleRows<3>(6) = (J * P_new.middleRows<3>(6)).eval();
  P_new.middleCols<3>(6) = (P_new.middleCols<3>(6) * J.transpose()).eval();
  Symmetrize(P_new);
  const Eigen::Quaterniond q_new = Canonical((internal::QuaternionExp(dtheta) * q_est).normalized());
  const Eigen::Vector3d p_new = predicted->position + dx.segment<3>(0);
  const Eigen::Vector3d v_new = predicted->velocity + dx.segment<3>(3);
  const Eigen::Vector3d w_new = predicted->angular_velocity + dx.segment<3>(9);
  if (!dx.allFinite() || !P_new.allFinite() || !q_new.coeffs().allFinite()) return MeasurementStatus::kRejectedInvalid;

  state_.time = t;
  state_.position = p_new;
  state_.velocity = v_new;
  state_.quaternion = Wxyz(q_new);
  state_.angular_velocity = w_new;
  state_.covariance = P_new;
  last_nis_ = nis;
  return MeasurementStatus::kAccepted;
}

}  // namespace tvcbf
