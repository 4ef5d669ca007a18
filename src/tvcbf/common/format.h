#pragma once
// One way to print numbers in messages: the shortest decimal that reads back
// as the same double (0.1 prints as "0.1", 0.1 + 0.2 as "0.30000000000000004"),
// "nan", "inf" and "-inf" for the non-finite values. Vectors print as
// "[a,b,c]" (as a JSON list is shown), matrices as "[[a, b], [c, d]]" (rows).

#include <string>

#include <Eigen/Core>

namespace tvcbf {

std::string FormatNumber(double v);
std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v);
std::string FormatMatrix(const Eigen::Ref<const Eigen::MatrixXd>& M);

}  // namespace tvcbf
