#pragma once
// The io module's input errors. All derive from tvcbf::InputError (a
// std::invalid_argument, tvcbf/common/check.h), so one handler catches any
// bad input; what() is the complete message, naming the file (where there is
// one), the dotted field and the value.

#include "tvcbf/common/check.h"

namespace tvcbf::io {

/// An invalid field of a JSON / YAML document ("pairs[3].a.radius must be ..., got -1").
class JsonInputError : public InputError {
 public:
  using InputError::InputError;
};

/// A problem with a scenario file or an override ("FILE: controller.k must be ...").
class ScenarioError : public InputError {
 public:
  using InputError::InputError;
};

/// A problem with a robot file or the URDF it names ("FILE: primitives.3.radius ...").
class RobotFileError : public InputError {
 public:
  using InputError::InputError;
};

/// A URDF the loader cannot use; the message starts with the URDF's name.
class UrdfError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace tvcbf::io

namespace tvcbf::io {

/// A mesh file that cannot be used (unreadable, empty, not closed); the
/// message starts with the file.
class MeshError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace tvcbf::io
