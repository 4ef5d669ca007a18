#pragma once
// Triangle meshes from files (assimp: STL ASCII and binary, OBJ, Collada DAE
// and the other formats assimp reads), for collision geometry: a mesh becomes
// its convex hull (tvcbf/hull/convex_hull.h), and FCL's ground truth can use
// the mesh itself.
//
// Vertices are in the mesh file's frame with every node transform of the
// file applied (a DAE's <unit> scale included; its up axis is NOT rotated to
// assimp's Y-up: URDF meshes are read as ROS does), then multiplied by
// `scale` per axis (URDF <mesh scale>). Vertices are welded by exact
// position, so the triangles index a shared vertex list.
//
// Problems throw MeshError whose message starts with the file: a file that
// does not exist or cannot be read, bytes assimp cannot parse (with assimp's
// message), no triangles, non-finite coordinates, a bad scale, and a mesh
// that is not closed (an edge not shared by exactly two triangles: a hull of
// an open surface may not be the solid the author meant).

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/geometry/triangle_mesh.h"
#include "tvcbf/io/errors.h"

namespace tvcbf::io {

using ::tvcbf::TriangleMesh;

/// Reads a mesh file (the format from its contents and extension).
TriangleMesh LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// Parses mesh bytes; `format_hint` is the file extension ("stl", "obj",
/// "dae"), `source` names the mesh in messages.
TriangleMesh ParseMeshBytes(std::string_view bytes, std::string_view format_hint, const std::string& source,
                            const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// "" when every edge is shared by exactly two triangles, else a description
/// of the first offending edge and the number of such edges.
std::string ClosedMeshProblem(const TriangleMesh& mesh);

/// The mesh as binary STL bytes (for tests and generated assets).
std::string ToBinaryStl(const TriangleMesh& mesh);

}  // namespace tvcbf::io
