#include "tvcbf/geometry/pose.h"

#include <cmath>
#include <stdexcept>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {

void RequireRigid(const Pose& X, const std::string& what) {
  if (!X.translation().allFinite() || !X.rotation().allFinite()) ThrowInputError({}, what + " must be finite");
  const double err = (X.rotation().transpose() * X.rotation() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err < 1e-9) || !(X.rotation().determinant() > 0)) {
    ThrowInputError({}, what + " must be a rotation (orthonormal, determinant +1), got an error of " + FormatNumber(err));
  }
}

Pose Pose::FromPositionQuaternion(const Eigen::Vector3d& p, const Eigen::Vector4d& wxyz) {
  TVCBF_THROW_UNLESS(p.allFinite(), "position", "must be finite, got " + FormatVector(p));
  // Normalised robustly: divided by the largest |entry| first, so that the
  // norm of huge entries (e.g. 1e200) does not overflow to inf (which would
  // make every entry 0, the identity) and that of tiny ones does not
  // underflow. The scaled vector has norm in [1, 2]; `norm` is the true norm
  // (inf if it overflows, which still passes the non-zero check).
  const double scale = wxyz.cwiseAbs().maxCoeff();
  const Eigen::Vector4d scaled = scale > 0 ? Eigen::Vector4d(wxyz / scale) : wxyz;
  const double norm = scale * scaled.norm();
  TVCBF_THROW_UNLESS(wxyz.allFinite() && norm > 1e-12, "quaternion", "must be finite and non-zero, got " + FormatVector(wxyz));
  const Eigen::Vector4d u = scaled / scaled.norm();
  const Eigen::Quaterniond q(u[0], u[1], u[2], u[3]);
  return Pose(p, q.toRotationMatrix());
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) {
    Eigen::Matrix3d K;
    K << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
    return Eigen::Matrix3d::Identity() + K;
  }
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

Pose Pose::Perturbed(const Vector6d& delta) const {
  return Pose(p_ + delta.head<3>(), ExpSO3(delta.tail<3>()) * R_);
}

}  // namespace tvcbf
