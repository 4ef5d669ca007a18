// The MuJoCo entry points of a build without MuJoCo (TVCBF_WITH_MUJOCO=OFF):
// each says so. The kinematic arm plant is unaffected.
#include <stdexcept>

#include "tvcbf/sim/arm_sim.h"

namespace tvcbf::sim {
namespace {

[[noreturn]] void Unavailable(const char* what) {
  throw std::runtime_error(std::string(what) + ": tvcbf was built without MuJoCo (TVCBF_WITH_MUJOCO=OFF); "
                           "use plant: kinematic, or rebuild with libmujoco-dev and -DTVCBF_WITH_MUJOCO=ON");
}

}  // namespace

bool HaveMujoco() { return false; }
std::unique_ptr<ArmPlant> MakeMujocoArmPlant(const Scenario&) { Unavailable("plant: mujoco"); }
std::string MujocoModelXml(const Scenario&) { Unavailable("MujocoModelXml"); }
std::vector<Pose> MujocoFramePoses(const Scenario&, const Eigen::VectorXd&) { Unavailable("MujocoFramePoses"); }
Eigen::VectorXd MujocoMassMatrixDiagonal(const Scenario&, const Eigen::VectorXd&) { Unavailable("MujocoMassMatrixDiagonal"); }

}  // namespace tvcbf::sim
