#include "tvcbf/common/format.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace tvcbf {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (precision == 17 || std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i > 0 ? "," : "") + FormatNumber(v[i]);
  return s + "]";
}

std::string FormatMatrix(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  std::string s = "[";
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    s += r > 0 ? ", [" : "[";
    for (Eigen::Index c = 0; c < M.cols(); ++c) s += (c > 0 ? ", " : "") + FormatNumber(M(r, c) + 0.0);  // + 0.0: no "-0"
    s += "]";
  }
  return s + "]";
}

}  // namespace tvcbf
