#pragma once
// Serial kinematic chains (robot arms) and the robot's collision primitives,
// in the Model / Data style: a ChainModel (constant: frames, joints, limits)
// and a ChainData workspace (preallocated from the model, overwritten by every
// call), with free functions for forward kinematics and Jacobians.
//
// Frames. Frame 0 is the base (placed in the world at base_pose()); every
// other frame f has a parent frame (index < f) and a fixed transform X_PJ from
// the parent frame to f's joint frame. If f is moved by a joint, f is the
// joint frame moved by the joint (URDF convention): revolute about `axis`
// (child frame coordinates, through the joint frame's origin) or prismatic
// along it; otherwise f is the joint frame itself (a fixed frame). The movable
// joints form one chain: joint i's parent frame is moved by joints 0..i-1.
//
// Jacobians are world-aligned geometric Jacobians of a point: for a point p
// rigidly attached to frame f, the twist [v; w] = J qdot has v the velocity of
// p and w the angular velocity of f, both in world coordinates. This matches
// the pose-derivative convention of the collision module ([d/dp, d/dtheta]
// with world-frame small rotations): d alpha / dq = grad_p^T J_v + grad_theta^T J_w.
//
// ForwardKinematics, PrimitivePoses and the Jacobian functions allocate
// nothing. Every function throws std::invalid_argument naming the field and
// the value on bad input (wrong q size, non-finite q, index out of range,
// data made for another model, wrong Jacobian size). Precondition of every
// query of a data (Jacobians, JointInertiaDiagonal, PrimitivePoses): one
// ForwardKinematics on it; before that they throw std::logic_error.

#include <functional>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tvcbf/geometry/pose.h"
#include "tvcbf/geometry/shape.h"
#include "tvcbf/common/enum_names.h"

namespace tvcbf {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

enum class JointType { kRevolute, kPrismatic };

std::string_view JointTypeName(JointType type);

inline constexpr EnumNames<JointType, 2> kJointTypeNames{{{JointType::kRevolute, "revolute"}, {JointType::kPrismatic, "prismatic"}}};
constexpr const auto& NamesOf(JointType) { return kJointTypeNames; }

/// Limits of a joint (rad, rad/s, Nm for revolute; m, m/s, N for prismatic).
/// Infinite values mean "no limit".
struct JointLimits {
  double q_min = -std::numeric_limits<double>::infinity();
  double q_max = std::numeric_limits<double>::infinity();
  double v_max = std::numeric_limits<double>::infinity();   ///< |qdot| <= v_max, > 0
  double effort = std::numeric_limits<double>::infinity();  ///< |tau| <= effort, > 0
};

/// A movable one-degree-of-freedom joint.
struct ChainJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit (normalised on insertion), joint frame coordinates
  JointLimits limits;
  int frame = -1;  ///< the frame this joint moves (set by ChainModel::AddJointFrame)
};

/// Mass properties of a link in its frame (URDF <inertial>); zero mass: none.
/// Not used by the kinematics; kept for dynamics.
struct LinkInertial {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass, frame coordinates
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the centre of mass, frame axes
};

/// A frame of the chain (a link frame).
struct ChainFrame {
  std::string name;
  int parent = -1;          ///< parent frame; -1 for the base frame
  Pose X_PJ;                ///< parent frame -> joint frame (this frame at q = 0)
  int joint = -1;           ///< the movable joint between parent and this frame, -1: fixed
  int num_supporting = 0;   ///< joints 0..num_supporting-1 move this frame
  LinkInertial inertial;
};

/// The constant description of a serial chain. Build it with AddJointFrame /
/// AddFixedFrame (or the URDF loader, tvcbf/io/urdf_loader.h); every
/// insertion is validated.
class ChainModel {
 public:
  /// A chain holding only its base frame (index 0).
  explicit ChainModel(std::string base_frame = "base", const LinkInertial& base_inertial = {});

  /// Adds a frame moved by `joint` relative to `parent`; returns its index.
  /// Throws std::invalid_argument on a duplicate or empty name, a parent out
  /// of range, a parent not moved by every earlier joint (not a chain), a
  /// non-rigid X_PJ, a zero or non-finite axis, or bad limits.
  int AddJointFrame(std::string name, int parent, const Pose& X_PJ, ChainJoint joint, const LinkInertial& inertial = {});
  /// Adds a frame rigidly attached to `parent`; returns its index.
  int AddFixedFrame(std::string name, int parent, const Pose& X_PF, const LinkInertial& inertial = {});

  /// The pose of the base frame in the world (default identity).
  const Pose& base_pose() const { return base_pose_; }
  void set_base_pose(const Pose& X_WBase);

  int nq() const { return static_cast<int>(joints_.size()); }
  int num_frames() const { return static_cast<int>(frames_.size()); }
  const std::vector<ChainFrame>& frames() const { return frames_; }
  const std::vector<ChainJoint>& joints() const { return joints_; }
  const ChainFrame& frame(int i) const { return frames_.at(static_cast<size_t>(i)); }
  const ChainJoint& joint(int i) const { return joints_.at(static_cast<size_t>(i)); }

  /// Index of the frame named `name`; throws std::invalid_argument listing the frames.
  int FrameIndex(std::string_view name) const;
  bool HasFrame(std::string_view name) const { return index_.find(name) != index_.end(); }

  /// Per-joint limit vectors (size nq).
  Eigen::VectorXd PositionLowerLimits() const;
  Eigen::VectorXd PositionUpperLimits() const;
  Eigen::VectorXd VelocityLimits() const;
  Eigen::VectorXd EffortLimits() const;

 private:
  int AddFrame(ChainFrame frame);

  Pose base_pose_;
  std::vector<ChainFrame> frames_;
  std::vector<ChainJoint> joints_;
  std::map<std::string, int, std::less<>> index_;
};

/// Workspace of a ChainModel: the results of the last ForwardKinematics.
struct ChainData {
  explicit ChainData(const ChainModel& model);

  std::vector<Pose> X_WF;               ///< world pose of every frame
  std::vector<Eigen::Vector3d> axis_W;  ///< world axis of every joint
  Eigen::VectorXd q;                    ///< the configuration of the last call
  /// Set by ForwardKinematics. Every query of the data (Jacobians, inertia,
  /// primitive poses) requires it and throws std::logic_error before the first
  /// ForwardKinematics (the poses would be identities and the Jacobians zero).
  bool has_kinematics = false;
};

/// World pose of every frame at configuration q (size nq, finite).
void ForwardKinematics(const ChainModel& model, ChainData& data, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Jacobian (6 x nq) of the point p_W rigidly attached to `frame`, at the
/// configuration of the last ForwardKinematics. Columns of joints that do
/// not move the frame are zero.
void PointJacobian(const ChainModel& model, const ChainData& data, int frame, const Eigen::Vector3d& p_W,
                   Eigen::Ref<Matrix6Xd> J);
/// Jacobian of the origin of `frame`.
void FrameJacobian(const ChainModel& model, const ChainData& data, int frame, Eigen::Ref<Matrix6Xd> J);

/// The diagonal of the joint-space inertia matrix M(q) at the configuration
/// of the last ForwardKinematics (size nq): for joint i, the inertia about its
/// axis of every link it moves with the other joints locked (revolute:
/// sum m |a x (c - o)|^2 + a^T I_c a, kg m^2; prismatic: the moved mass, kg),
/// from the frames' LinkInertial. Used to derive servo gains and
/// acceleration limits from a URDF (sim::CompleteDefaults).
void JointInertiaDiagonal(const ChainModel& model, const ChainData& data, Eigen::Ref<Eigen::VectorXd> diagonal);

// ------------------------------------------------------------------ robot = chain + primitives

/// Where a collision primitive sits: its body frame P in the frame L of a link.
struct PrimitiveAttachment {
  std::string name;  ///< for messages and logs (may be empty)
  int frame = 0;     ///< the link frame L (index in the chain)
  Pose X_LP;
};

/// A chain with convex collision primitives attached to its frames.
/// `shapes` and `attachments` are parallel (shapes can be handed to
/// SafetyFilter as they are).
struct RobotModel {
  ChainModel chain;
  std::vector<Shape> shapes;
  std::vector<PrimitiveAttachment> attachments;

  RobotModel() = default;
  explicit RobotModel(ChainModel c) : chain(std::move(c)) {}

  /// Attaches `shape` at X_LP in `frame`; returns the primitive's index.
  /// Throws std::invalid_argument on a frame out of range or a non-rigid X_LP.
  int AddPrimitive(const Shape& shape, int frame, const Pose& X_LP, std::string name = {});
  int num_primitives() const { return static_cast<int>(shapes.size()); }
};

/// Workspace of a RobotModel.
struct RobotData {
  explicit RobotData(const RobotModel& model);

  ChainData chain;
  std::vector<Pose> X_WP;  ///< world pose of every primitive (valid once has_primitive_poses)
  bool has_primitive_poses = false;  ///< set by PrimitivePoses (and so by ForwardKinematics)
};

/// Chain forward kinematics followed by PrimitivePoses.
void ForwardKinematics(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q);
/// World pose X_WP of every primitive from data.chain (after the chain FK).
void PrimitivePoses(const RobotModel& model, RobotData& data);
/// Jacobian (6 x nq) of primitive i's origin: [v; w] = J qdot, v the velocity
/// of the primitive's origin, w its angular velocity, world coordinates.
void PrimitiveJacobian(const RobotModel& model, const RobotData& data, int i, Eigen::Ref<Matrix6Xd> J);

}  // namespace tvcbf
