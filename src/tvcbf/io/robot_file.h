#pragma once
// Robot files (YAML): a URDF chain plus collision primitives attached to its
// links -> RobotModel. Format (models/fr3/collision.yaml):
//
//   urdf: fr3.urdf              # relative to the robot file
//   base_link: fr3_link0
//   tip_link: fr3_hand_tcp      # the chain is the URDF path base_link -> tip_link
//   base_pose: {position: [0, 0, 0], quaternion: [1, 0, 0, 0]}   # optional
//   primitives:
//     - {name: link3, link: fr3_link3, type: capsule, radius: 0.09, length: 0.15,
//        position: [0, 0, -0.145], quaternion: [0.7071067811865476, 0, -0.7071067811865476, 0]}
//
// Each primitive is a SHAPE (docs/cli.md) whose pose (position required,
// quaternion optional, [w, x, y, z]) is X_LP, its body frame in the frame of
// `link`. Parsing is strict: unknown keys, wrong types and bad values throw
// RobotFileError whose message starts with the file and names the field and
// the value, e.g.
//
//   models/fr3/collision.yaml: primitives.3.radius must be finite and > 0, got -1
//   models/fr3/collision.yaml: primitives.0.link "fr3_link9" is not in the chain fr3_link0 -> fr3_hand_tcp (...)
//
// URDF problems keep the URDF loader's message (which starts with the URDF
// file), prefixed with the robot file.

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "tvcbf/io/errors.h"
#include "tvcbf/kinematics/serial_chain.h"

namespace tvcbf::io {


/// Applies a collision file (the robot-file format; only `primitives` and
/// `base_pose` are used, the chain is `robot`'s) to a robot loaded from its
/// URDF: a primitive named like one of robot's replaces it in place, any
/// other is added. Throws RobotFileError naming the file and the field.
void ApplyCollisionFile(const std::string& file, RobotModel* robot);

/// Reads a robot file (and the URDF it names).
RobotModel LoadRobotFile(const std::string& file);

/// Parses a robot document already read (YAML converted to JSON, see
/// scenario_file.h). `file` names it in messages and anchors the relative
/// URDF path.
RobotModel ParseRobotFile(const nlohmann::json& doc, const std::string& file);

}  // namespace tvcbf::io
