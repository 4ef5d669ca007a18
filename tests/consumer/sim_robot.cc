// Consumer of tvcbf::robot (the FR3 URDF installed in share/tvcbf/models) and
// tvcbf::sim (FCL signed distance between tvcbf shapes).
#include <cmath>
#include <cstdio>
#include <string>

#include "tvcbf/kinematics/urdf_loader.h"
#include "tvcbf/sim/fcl_geometry.h"

using namespace tvcbf;

int main() {
  const std::string urdf = std::string(TVCBF_DATA_DIR) + "/models/fr3/fr3.urdf";
  const ChainModel chain = ChainFromUrdfFile(urdf, "fr3_link0", "fr3_hand_tcp");
  ChainData data(chain);
  ForwardKinematics(chain, data, Eigen::VectorXd::Zero(chain.nq()));
  const Eigen::Vector3d tip = data.X_WF.back().p_WB;
  std::printf("robot: %s nq=%d frames=%d tip at q=0: [%.4f, %.4f, %.4f]\n", urdf.c_str(), chain.nq(),
              chain.num_frames(), tip.x(), tip.y(), tip.z());
  if (chain.nq() != 7 || !(tip.z() > 0.5)) return 1;

  const sim::FclShape a = sim::MakeFclShape(Shape::Sphere(0.5));
  const sim::FclShape b = sim::MakeFclShape(Shape::Sphere(1.5));
  const double d = sim::FclSignedDistance(a, Pose::FromPositionQuaternion({-2, 0, 0}, {1, 0, 0, 0}), b,
                                          Pose::FromPositionQuaternion({2, 0, 0}, {1, 0, 0, 0}));
  std::printf("sim: FCL signed distance=%.9f\n", d);
  if (std::abs(d - 2.0) > 1e-6) return 1;
  std::printf("consumer_sim_robot: OK\n");
  return 0;
}
