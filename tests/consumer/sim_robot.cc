// Consumer of tvcbf::io (the FR3 URDF installed in share/tvcbf/models) and
// tvcbf::fcl (FCL signed distance between tvcbf shapes).
#include <cmath>
#include <cstdio>
#include <string>

#include "tvcbf/io/urdf_loader.h"
#include "tvcbf/fcl/fcl_geometry.h"

using namespace tvcbf;

int main() {
  const std::string urdf = std::string(TVCBF_DATA_DIR) + "/models/fr3/fr3.urdf";
  const ChainModel chain = io::ChainFromUrdfFile(urdf, "fr3_link0", "fr3_hand_tcp");
  ChainData data(chain);
  ForwardKinematics(chain, data, Eigen::VectorXd::Zero(chain.nq()));
  const Eigen::Vector3d tip = data.X_WF.back().translation();
  std::printf("robot: %s nq=%d frames=%d tip at q=0: [%.4f, %.4f, %.4f]\n", urdf.c_str(), chain.nq(),
              chain.num_frames(), tip.x(), tip.y(), tip.z());
  if (chain.nq() != 7 || !(tip.z() > 0.5)) return 1;

  const FclShape a = MakeFclShape(Shape::Sphere(0.5));
  const FclShape b = MakeFclShape(Shape::Sphere(1.5));
  const double d = FclSignedDistance(a, Pose::FromPositionQuaternion({-2, 0, 0}, {1, 0, 0, 0}), b,
                                          Pose::FromPositionQuaternion({2, 0, 0}, {1, 0, 0, 0}));
  std::printf("sim: FCL signed distance=%.9f\n", d);
  if (std::abs(d - 2.0) > 1e-6) return 1;
  std::printf("consumer_sim_robot: OK\n");
  return 0;
}
