// Consumer of tvcbf::tool: an installed arm scenario (its robot file found
// through ../models as in the source tree) and the MuJoCo model built from it.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "tvcbf/io/scenario_file.h"
#include "tvcbf/sim/arm_sim.h"

using namespace tvcbf;

int main() {
  const std::string file = std::string(TVCBF_DATA_DIR) + "/scenarios/fr3_board_top.yaml";
  const sim::Scenario s = io::LoadScenario(file, {"duration=0.5"});
  if (s.robot_type != sim::RobotType::kArm || !s.arm.model) return 1;
  RobotData d(*s.arm.model);
  ForwardKinematics(*s.arm.model, d, s.arm.qbar);
  if (!sim::HaveMujoco()) {  // a tvcbf built with TVCBF_WITH_MUJOCO=OFF
    std::printf("tool: %s: %d primitives; built without MuJoCo\nconsumer_tool: OK\n", s.name.c_str(),
                s.arm.model->num_primitives());
    return 0;
  }
  const std::vector<Pose> mj = sim::MujocoFramePoses(s, s.arm.qbar);
  double err = 0;
  if (mj.size() != d.chain.X_WF.size()) return 1;
  for (size_t f = 0; f < mj.size(); ++f) err = std::max(err, (mj[f].translation() - d.chain.X_WF[f].translation()).norm());
  std::printf("tool: %s: %d primitives, duration %.2f s; MuJoCo vs kinematics %zu frames, max error %.2e m\n",
              s.name.c_str(), s.arm.model->num_primitives(), s.duration, mj.size(), err);
  if (err > 1e-9) return 1;
  std::printf("consumer_tool: OK\n");
  return 0;
}
