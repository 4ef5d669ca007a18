#pragma once
// URDF -> ChainModel (urdfdom). The only part of tvcbf that touches urdfdom;
// it lives in the io module (tvcbf::io), not in the core.
//
// The chain is the URDF path from base_link to tip_link: every joint on it
// becomes a frame named after its child link (revolute and prismatic joints
// become movable joints with their limits, continuous joints revolute joints
// without position limits, fixed joints fixed frames). Links hanging off the
// path are ignored. With an empty tip_link the chain follows the only child
// of each link from base_link to a leaf, and a link with several children is
// an error (the description is not a serial chain). With an empty base_link
// the chain starts at the URDF's root link.
//
// The base frame is base_link at the identity (ChainModel::set_base_pose
// places it). Each frame keeps its link's <inertial>.
//
// Problems throw UrdfError whose message starts with the source (file name)
// and names the link or joint: a missing link, a tip not below the base, a
// branching link, floating / planar / mimic joints on the chain, bad limits,
// a file that cannot be read, or XML that urdfdom rejects (with urdfdom's
// own message).

#include <stdexcept>
#include <string>

#include "tvcbf/io/errors.h"
#include "tvcbf/kinematics/serial_chain.h"

namespace tvcbf::io {

/// Parses URDF text; `source` names it in messages.
ChainModel ChainFromUrdfString(const std::string& urdf_xml, const std::string& base_link, const std::string& tip_link,
                               const std::string& source = "URDF");

/// Reads and parses a URDF file.
ChainModel ChainFromUrdfFile(const std::string& file, const std::string& base_link, const std::string& tip_link);

}  // namespace tvcbf::io
