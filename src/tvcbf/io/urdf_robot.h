#pragma once
// A robot (chain + collision primitives) from its URDF, as Pinocchio's
// buildGeomFromUrdf, MoveIt and Drake do it (docs/robots.md).
//
//   io::UrdfRobotOptions o;
//   o.base_link = "ur5e_base_link"; o.tip_link = "ur5e_tool0";
//   o.package_dirs = {"/opt/ros/share"};
//   RobotModel robot = io::LoadUrdfRobot("ur5e.urdf", o);
//
// The chain is the URDF path base_link -> tip_link (urdf_loader.h). Every
// <collision> of every link on the chain becomes a primitive attached to the
// link at the element's <origin>:
//
//   <sphere radius>          sphere
//   <box size>               box
//   <cylinder radius length> cylinder (URDF: along the geometry z axis; a tvcbf
//                            cylinder lies along body x, so X_LP = X_LG Ry(-pi/2))
//   <capsule radius length>  capsule (the URDF extension; length of the
//                            cylindrical part, along z)
//   <mesh filename [scale]>  the convex hull of the mesh's vertices as a
//                            polytope (at most hull_max_faces half-spaces, an
//                            outer approximation beyond; hull/convex_hull.h),
//                            whose body origin is the hull's centroid
//
// Capsule fusion (fuse_capsules, default on): a cylinder of radius r and
// length L with a sphere of radius r centred on each of its end caps (the
// convention of franka_description and others) is the same set as a capsule
// (r, L): the three become that one capsule, named after the cylinder.
//
// Primitive names: the element's name attribute, else "<link>_<k>" (k: the
// element's index in the link). Order: chain order, then document order.
//
// Mesh file names: "package://NAME/rest" is DIR/NAME/rest for the first DIR
// of package_dirs, then of ROS_PACKAGE_PATH (when use_ros_package_path), where
// that file exists; "file:///abs" is /abs; a relative name is relative to the
// URDF's folder.
//
// Every problem throws UrdfError whose message starts with the URDF and
// names the link, the element and the path, e.g.
//
//   ur5e.urdf: link "ur5e_link6" <collision> 0 ("wrist3"): mesh "package://ur/x.stl" resolves nowhere (looked in: ...)

#include <string>
#include <utility>
#include <vector>

#include "tvcbf/hull/convex_hull.h"
#include "tvcbf/io/errors.h"
#include "tvcbf/kinematics/serial_chain.h"

namespace tvcbf::io {

struct UrdfRobotOptions {
  std::string base_link;                   ///< required unless the URDF is one chain from its root
  std::string tip_link;                    ///< empty: follow the only child to a leaf
  std::vector<std::string> package_dirs;   ///< where package://NAME lives: DIR/NAME
  bool use_ros_package_path = true;        ///< also search ROS_PACKAGE_PATH (after package_dirs)
  bool fuse_capsules = true;
  int hull_max_faces = kDefaultHullMaxFaces;
};

/// Where a primitive came from (for reports and logs).
struct CollisionSource {
  std::string link;
  std::string element;             ///< "sphere", "box", "cylinder", "capsule", "mesh", "capsule (fused)"
  std::string file;                ///< mesh: the resolved file
  int mesh_vertices = 0;           ///< mesh: welded vertices
  int hull_facets = 0;             ///< mesh: facets of the exact hull
  bool approximated = false;       ///< mesh: an outer approximation within hull_max_faces
  double hausdorff = 0;            ///< mesh: its Hausdorff distance to the hull (m)
};

struct UrdfRobot {
  RobotModel model;
  std::vector<CollisionSource> sources;  ///< parallel to model.shapes
};

/// Reads the URDF file and its meshes.
UrdfRobot LoadUrdfRobot(const std::string& file, const UrdfRobotOptions& options);

/// The same from URDF text; relative mesh names resolve against base_dir,
/// `source` names the URDF in messages.
UrdfRobot ParseUrdfRobot(const std::string& xml, const UrdfRobotOptions& options, const std::string& source,
                         const std::string& base_dir);

/// The <disable_collisions link1 link2/> pairs of an SRDF file (MoveIt's
/// semantic description); throws UrdfError naming the file on bad XML or a
/// pair without both links.
std::vector<std::pair<std::string, std::string>> LoadSrdfDisabledCollisions(const std::string& file);

/// Resolves a URDF mesh filename (package://, file://, relative); throws
/// UrdfError(`where` + ...) if it exists nowhere.
std::string ResolveMeshPath(const std::string& filename, const UrdfRobotOptions& options, const std::string& base_dir,
                            const std::string& where);

}  // namespace tvcbf::io
