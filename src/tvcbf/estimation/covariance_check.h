#pragma once
// Validation of covariance-like 3x3 settings, shared by the estimators.

#include <string_view>

#include <Eigen/Core>

namespace tvcbf::internal {

/// Checks that M is finite, symmetric (to 1e-9 relative) and positive
/// definite (smallest eigenvalue > 0) or, if !definite, semidefinite
/// (>= -1e-12 * scale); returns the symmetrised matrix. Throws
/// std::invalid_argument "<prefix>.<field> must be ..., got ..." otherwise.
Eigen::Matrix3d ValidateCovariance(std::string_view prefix, std::string_view field, const Eigen::Matrix3d& M,
                                   bool definite);

/// A standard deviation: finite and > 0, or InputError "<prefix>.<field> must be finite and > 0, got v".
void ValidateStd(std::string_view prefix, std::string_view field, double v);

/// A Mahalanobis gate: > 0 (+inf disables gating), or InputError "<prefix>.gate_chi2 ...".
void ValidateGate(std::string_view prefix, double gate_chi2);

}  // namespace tvcbf::internal
