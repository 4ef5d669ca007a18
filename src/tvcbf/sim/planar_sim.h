#pragma once
// The planar robot's half of the run loop (run.h): the paper's single
// integrator p_dot = [u; 0] with primitives at fixed offsets, a position
// sensor (world or robot frame, Gaussian noise on x and y), one position
// Kalman filter per obstacle, and the controllers of a scenario's
// `controller` section (our TVCBF-QP or the static CBF, the circular CBF, the
// MPC, or none).

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tvcbf/sim/run.h"

namespace tvcbf::sim {

struct ControllerOutput {
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  std::string_view status, qp_status;
  Eigen::VectorXd values;  ///< the barrier values the controller used (log columns h_ctrl_<value_names()>)
  double max_slack = 0;
  bool escaped = false;  ///< TVCBF with controller.escape: the command is the escape's
};

/// A planar controller built from a scenario's `controller` section.
class Controller {
 public:
  virtual ~Controller() = default;
  /// One tick; allocation-free after construction for the TVCBF and the
  /// circular CBF. `out->values` must be sized value_names().size().
  virtual void Step(const ControllerInput& in, ControllerOutput* out) = 0;
  const std::vector<std::string>& value_names() const { return names_; }

 protected:
  std::vector<std::string> names_;
};

std::unique_ptr<Controller> MakeController(const Scenario& scenario);

/// Runs a validated planar scenario (RunScenario dispatches here).
RunResult RunPlanarScenario(const Scenario& scenario, const RunOptions& options = {});

}  // namespace tvcbf::sim
