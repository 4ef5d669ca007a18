#pragma once
// A triangle mesh: vertices and the triangles indexing them. Collision
// meshes are read by the io module (tvcbf/io/mesh_file.h), made convex by
// the hull module and used as the ground truth by the fcl module.

#include <array>
#include <vector>

#include <Eigen/Core>

namespace tvcbf {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  ///< indices into vertices
};

}  // namespace tvcbf
