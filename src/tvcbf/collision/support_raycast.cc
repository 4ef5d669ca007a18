// PLACEHOLDER: being written.
#include "tvcbf/collision/scaling.h"
namespace tvcbf::internal {
void SolveScalingSupportRaycast(const Shape&, const Pose&, const Shape&, const Pose&, const ScalingSettings&, ScalingResult& r) {
  r.status = ScalingStatus::kNumericalError;
}
}  // namespace tvcbf::internal
