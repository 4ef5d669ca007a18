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

}  // namespace tvcbf::internal
