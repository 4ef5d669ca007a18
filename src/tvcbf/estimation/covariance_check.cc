#include "tvcbf/estimation/covariance_check.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace tvcbf::internal {
Eigen::Matrix3d ValidateCovariance(std::string_view prefix, std::string_view field, const Eigen::Matrix3d& M,
                                   bool definite) {
  const auto fail = [&](const std::string& f, const std::string& what) {
    ThrowInputError(std::string(prefix) + "." + f, what);
  };
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(M(i, j))) {
        fail(std::string(field) + "(" + std::to_string(i) + "," + std::to_string(j) + ")",
             "must be finite, got " + FormatNumber(M(i, j)));
      }
    }
  }
  const double scale = M.cwiseAbs().maxCoeff();
  const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-9 * scale) {
    fail(std::string(field), "must be symmetric, got max |M - M^T| = " + FormatNumber(asym) + " in " + FormatMatrix(M));
  }
  const Eigen::Matrix3d S = 0.5 * (M + M.transpose());
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (definite && !(lmin > 0)) {
    fail(std::string(field), "must be positive definite, got smallest eigenvalue " + FormatNumber(lmin) + " of " + FormatMatrix(M));
  }
  if (!definite && !(lmin >= -1e-12 * scale)) {
    fail(std::string(field), "must be positive semidefinite, got smallest eigenvalue " + FormatNumber(lmin) + " of " + FormatMatrix(M));
  }
  return S;
}

void ValidateStd(std::string_view prefix, std::string_view field, double v) {
  TVCBF_THROW_UNLESS(std::isfinite(v) && v > 0, std::string(prefix) + "." + std::string(field),
                     "must be finite and > 0, got " + FormatNumber(v));
}

void ValidateGate(std::string_view prefix, double gate_chi2) {
  TVCBF_THROW_UNLESS(gate_chi2 > 0, std::string(prefix) + ".gate_chi2",
                     "must be > 0 (or +inf to disable gating), got " + FormatNumber(gate_chi2));
}

}  // namespace tvcbf::internal
