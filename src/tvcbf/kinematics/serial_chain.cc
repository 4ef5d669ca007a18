#include "tvcbf/kinematics/serial_chain.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf {
namespace {

std::string Quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

void RequireInertial(const LinkInertial& I, const std::string& what) {
  if (!std::isfinite(I.mass) || I.mass < 0) ThrowInputError({}, what + ".mass must be finite and >= 0, got " + FormatNumber(I.mass));
  if (!I.com.allFinite()) ThrowInputError({}, what + ".com must be finite");
  if (!I.inertia.allFinite()) ThrowInputError({}, what + ".inertia must be finite");
}

// exp([a]x t) for a unit axis a: c I + s [a]x + (1 - c) a a^T.
Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& a, double t) {
  const double c = std::cos(t), s = std::sin(t), v = 1 - c;
  Eigen::Matrix3d R;
  R << c + v * a.x() * a.x(), v * a.x() * a.y() - s * a.z(), v * a.x() * a.z() + s * a.y(),  //
      v * a.y() * a.x() + s * a.z(), c + v * a.y() * a.y(), v * a.y() * a.z() - s * a.x(),    //
      v * a.z() * a.x() - s * a.y(), v * a.z() * a.y() + s * a.x(), c + v * a.z() * a.z();
  return R;
}

void RequireData(const ChainModel& model, const ChainData& data) {
  if (data.X_WF.size() != static_cast<size_t>(model.num_frames()) ||
      data.axis_W.size() != static_cast<size_t>(model.nq()) || data.q.size() != model.nq()) {
    ThrowInputError({}, "data was made for a different model (" + std::to_string(data.X_WF.size()) + " frames, " +
         std::to_string(data.axis_W.size()) + " joints; the model has " + std::to_string(model.num_frames()) +
         " frames, " + std::to_string(model.nq()) + " joints)");
  }
}

// The precondition of every query of a data: one ForwardKinematics on it.
void RequireKinematics(const ChainData& data, const char* query) {
  if (!data.has_kinematics) {
    throw std::logic_error(std::string(query) +
                           ": no configuration yet; call ForwardKinematics(model, data, q) on this data first "
                           "(before it the poses are identities and the Jacobians zero)");
  }
}

void RequireFrame(const ChainModel& model, int frame) {
  if (frame < 0 || frame >= model.num_frames()) {
    ThrowInputError({}, "frame must be in [0, " + std::to_string(model.num_frames()) + "), got " + std::to_string(frame));
  }
}

void RequireJacobian(const ChainModel& model, const Eigen::Ref<Matrix6Xd>& J) {
  if (J.cols() != model.nq()) {
    ThrowInputError({}, "J must have " + std::to_string(model.nq()) + " columns (one per joint), got " + std::to_string(J.cols()));
  }
}

}  // namespace

std::string_view JointTypeName(JointType type) { return EnumName(type); }

// ------------------------------------------------------------------ ChainModel

ChainModel::ChainModel(std::string base_frame, const LinkInertial& base_inertial) {
  ChainFrame base;
  base.name = std::move(base_frame);
  base.inertial = base_inertial;
  AddFrame(std::move(base));
}

int ChainModel::AddFrame(ChainFrame frame) {
  const std::string what = "frame " + Quoted(frame.name);
  if (frame.name.empty()) ThrowInputError({}, "frame name must not be empty (frame " + std::to_string(frames_.size()) + ")");
  if (HasFrame(frame.name)) ThrowInputError({}, what + " already exists");
  RequireInertial(frame.inertial, what + ".inertial");
  const int index = num_frames();
  index_.emplace(frame.name, index);
  frames_.push_back(std::move(frame));
  return index;
}

int ChainModel::AddJointFrame(std::string name, int parent, const Pose& X_PJ, ChainJoint joint,
                              const LinkInertial& inertial) {
  const std::string what = "joint " + Quoted(joint.name) + " (frame " + Quoted(name) + ")";
  if (joint.name.empty()) ThrowInputError({}, "joint name must not be empty (frame " + Quoted(name) + ")");
  for (const ChainJoint& j : joints_) {
    if (j.name == joint.name) ThrowInputError({}, "joint " + Quoted(joint.name) + " already exists");
  }
  if (parent < 0 || parent >= num_frames()) {
    ThrowInputError({}, what + ": parent must be in [0, " + std::to_string(num_frames()) + "), got " + std::to_string(parent));
  }
  if (frames_[static_cast<size_t>(parent)].num_supporting != nq()) {
    ThrowInputError({}, what + ": the parent frame " + Quoted(frames_[static_cast<size_t>(parent)].name) + " is moved by " +
         std::to_string(frames_[static_cast<size_t>(parent)].num_supporting) + " of the " + std::to_string(nq()) +
         " earlier joints; the joints must form a single chain");
  }
  RequireRigid(X_PJ, what + ": X_PJ");
  const double norm = joint.axis.norm();
  if (!joint.axis.allFinite() || !(norm > 1e-9)) {
    ThrowInputError({}, what + ": axis must be finite and non-zero, got [" + FormatNumber(joint.axis.x()) + ", " + FormatNumber(joint.axis.y()) + ", " +
         FormatNumber(joint.axis.z()) + "]");
  }
  joint.axis /= norm;
  const JointLimits& L = joint.limits;
  if (std::isnan(L.q_min) || std::isnan(L.q_max) || !(L.q_min <= L.q_max) || L.q_min == INFINITY ||
      L.q_max == -INFINITY) {
    ThrowInputError({}, what + ": limits must satisfy q_min <= q_max, got q_min = " + FormatNumber(L.q_min) + ", q_max = " + FormatNumber(L.q_max));
  }
  if (!(L.v_max > 0)) ThrowInputError({}, what + ": limits.v_max must be > 0, got " + FormatNumber(L.v_max));
  if (!(L.effort > 0)) ThrowInputError({}, what + ": limits.effort must be > 0, got " + FormatNumber(L.effort));

  ChainFrame f;
  f.name = std::move(name);
  f.parent = parent;
  f.X_PJ = X_PJ;
  f.joint = nq();
  f.num_supporting = nq() + 1;
  f.inertial = inertial;
  joint.frame = num_frames();
  const int index = AddFrame(std::move(f));
  joints_.push_back(std::move(joint));
  return index;
}

int ChainModel::AddFixedFrame(std::string name, int parent, const Pose& X_PF, const LinkInertial& inertial) {
  const std::string what = "frame " + Quoted(name);
  if (parent < 0 || parent >= num_frames()) {
    ThrowInputError({}, what + ": parent must be in [0, " + std::to_string(num_frames()) + "), got " + std::to_string(parent));
  }
  RequireRigid(X_PF, what + ": X_PF");
  ChainFrame f;
  f.name = std::move(name);
  f.parent = parent;
  f.X_PJ = X_PF;
  f.num_supporting = frames_[static_cast<size_t>(parent)].num_supporting;
  f.inertial = inertial;
  return AddFrame(std::move(f));
}

void ChainModel::set_base_pose(const Pose& X_WBase) {
  RequireRigid(X_WBase, "base_pose");
  base_pose_ = X_WBase;
}

int ChainModel::FrameIndex(std::string_view name) const {
  const auto it = index_.find(name);
  if (it != index_.end()) return it->second;
  std::string list;
  for (const ChainFrame& f : frames_) list += (list.empty() ? "" : ", ") + f.name;
  ThrowInputError({}, "frame " + Quoted(name) + " is not in the chain (frames: " + list + ")");
}

Eigen::VectorXd ChainModel::PositionLowerLimits() const {
  Eigen::VectorXd v(nq());
  for (int i = 0; i < nq(); ++i) v[i] = joints_[static_cast<size_t>(i)].limits.q_min;
  return v;
}
Eigen::VectorXd ChainModel::PositionUpperLimits() const {
  Eigen::VectorXd v(nq());
  for (int i = 0; i < nq(); ++i) v[i] = joints_[static_cast<size_t>(i)].limits.q_max;
  return v;
}
Eigen::VectorXd ChainModel::VelocityLimits() const {
  Eigen::VectorXd v(nq());
  for (int i = 0; i < nq(); ++i) v[i] = joints_[static_cast<size_t>(i)].limits.v_max;
  return v;
}
Eigen::VectorXd ChainModel::EffortLimits() const {
  Eigen::VectorXd v(nq());
  for (int i = 0; i < nq(); ++i) v[i] = joints_[static_cast<size_t>(i)].limits.effort;
  return v;
}

// ------------------------------------------------------------------ kinematics

ChainData::ChainData(const ChainModel& model)
    : X_WF(static_cast<size_t>(model.num_frames())),
      axis_W(static_cast<size_t>(model.nq()), Eigen::Vector3d::Zero()),
      q(Eigen::VectorXd::Zero(model.nq())) {}

void ForwardKinematics(const ChainModel& model, ChainData& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  RequireData(model, data);
  if (q.size() != model.nq()) {
    ThrowInputError({}, "q must have " + std::to_string(model.nq()) + " entries (one per joint), got " + std::to_string(q.size()));
  }
  for (int i = 0; i < model.nq(); ++i) {
    if (!std::isfinite(q[i])) {
      ThrowInputError({}, "q[" + std::to_string(i) + "] (joint " + Quoted(model.joints()[static_cast<size_t>(i)].name) +
           ") must be finite, got " + FormatNumber(q[i]));
    }
  }
  data.q = q;
  const std::vector<ChainFrame>& frames = model.frames();
  const std::vector<ChainJoint>& joints = model.joints();
  data.X_WF[0] = model.base_pose();
  for (size_t k = 1; k < frames.size(); ++k) {
    const ChainFrame& f = frames[k];
    const Pose& P = data.X_WF[static_cast<size_t>(f.parent)];
    Pose& X = data.X_WF[k];
    X.translation().noalias() = P.rotation() * f.X_PJ.translation();
    X.translation() += P.translation();
    X.rotation().noalias() = P.rotation() * f.X_PJ.rotation();
    if (f.joint >= 0) {
      const ChainJoint& j = joints[static_cast<size_t>(f.joint)];
      const double qj = q[f.joint];
      Eigen::Vector3d& a_W = data.axis_W[static_cast<size_t>(f.joint)];
      a_W.noalias() = X.rotation() * j.axis;  // the axis is fixed by its own rotation
      if (j.type == JointType::kRevolute) {
        if (j.axis.x() == 0 && j.axis.y() == 0) {
          // About +-z (every DH-derived joint): rotate the first two columns.
          const double c = std::cos(qj), s = j.axis.z() > 0 ? std::sin(qj) : -std::sin(qj);
          const Eigen::Vector3d x = X.rotation().col(0), y = X.rotation().col(1);
          X.rotation().col(0) = c * x + s * y;
          X.rotation().col(1) = c * y - s * x;
        } else {
          const Eigen::Matrix3d R_JF = AxisRotation(j.axis, qj);
          const Eigen::Matrix3d R_WJ = X.rotation();
          X.rotation().noalias() = R_WJ * R_JF;
        }
      } else {
        X.translation() += a_W * qj;
      }
    }
  }
  data.has_kinematics = true;
}

void PointJacobian(const ChainModel& model, const ChainData& data, int frame, const Eigen::Vector3d& p_W,
                   Eigen::Ref<Matrix6Xd> J) {
  RequireData(model, data);
  RequireKinematics(data, "PointJacobian");
  RequireFrame(model, frame);
  RequireJacobian(model, J);
  const std::vector<ChainJoint>& joints = model.joints();
  const int n = model.frames()[static_cast<size_t>(frame)].num_supporting;
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = joints[static_cast<size_t>(i)];
    const Eigen::Vector3d& a = data.axis_W[static_cast<size_t>(i)];
    if (j.type == JointType::kRevolute) {
      const Eigen::Vector3d r = p_W - data.X_WF[static_cast<size_t>(j.frame)].translation();
      J.col(i).head<3>() = a.cross(r);
      J.col(i).tail<3>() = a;
    } else {
      J.col(i).head<3>() = a;
      J.col(i).tail<3>().setZero();
    }
  }
  J.rightCols(model.nq() - n).setZero();
}

void FrameJacobian(const ChainModel& model, const ChainData& data, int frame, Eigen::Ref<Matrix6Xd> J) {
  RequireData(model, data);
  RequireFrame(model, frame);
  PointJacobian(model, data, frame, data.X_WF[static_cast<size_t>(frame)].translation(), J);
}

void JointInertiaDiagonal(const ChainModel& model, const ChainData& data, Eigen::Ref<Eigen::VectorXd> diagonal) {
  RequireData(model, data);
  RequireKinematics(data, "JointInertiaDiagonal");
  if (diagonal.size() != model.nq()) {
    ThrowInputError("diagonal", "must have size nq = " + std::to_string(model.nq()) + ", got " + std::to_string(diagonal.size()));
  }
  diagonal.setZero();
  for (int i = 0; i < model.nq(); ++i) {
    const ChainJoint& j = model.joint(i);
    const Eigen::Vector3d& a = data.axis_W[static_cast<size_t>(i)];
    const Eigen::Vector3d& o = data.X_WF[static_cast<size_t>(j.frame)].translation();
    double sum = 0;
    for (int f = 0; f < model.num_frames(); ++f) {
      const ChainFrame& fr = model.frame(f);
      if (fr.num_supporting <= i || fr.inertial.mass <= 0) continue;  // not moved by joint i, or massless
      const Pose& X = data.X_WF[static_cast<size_t>(f)];
      if (j.type == JointType::kPrismatic) {
        sum += fr.inertial.mass;
      } else {
        const Eigen::Vector3d c = X * fr.inertial.com;
        const Eigen::Matrix3d I_W = X.rotation() * fr.inertial.inertia * X.rotation().transpose();
        sum += fr.inertial.mass * a.cross(c - o).squaredNorm() + a.dot(I_W * a);
      }
    }
    diagonal[i] = sum;
  }
}

// ------------------------------------------------------------------ robot

int RobotModel::AddPrimitive(const Shape& shape, int frame, const Pose& X_LP, std::string name) {
  const std::string what = "primitive " + std::to_string(shapes.size()) + (name.empty() ? "" : " (" + Quoted(name) + ")");
  if (frame < 0 || frame >= chain.num_frames()) {
    ThrowInputError({}, what + ": frame must be in [0, " + std::to_string(chain.num_frames()) + "), got " + std::to_string(frame));
  }
  RequireRigid(X_LP, what + ": X_LP");
  shapes.push_back(shape);
  attachments.push_back(PrimitiveAttachment{std::move(name), frame, X_LP});
  return num_primitives() - 1;
}

namespace {

void RequireRobot(const RobotModel& model, const RobotData& data) {
  if (model.attachments.size() != model.shapes.size()) {
    ThrowInputError({}, "model has " + std::to_string(model.shapes.size()) + " shapes but " +
         std::to_string(model.attachments.size()) + " attachments");
  }
  if (data.X_WP.size() != model.shapes.size()) {
    ThrowInputError({}, "data was made for a different model (" + std::to_string(data.X_WP.size()) + " primitives; the model has " +
         std::to_string(model.shapes.size()) + ")");
  }
}

}  // namespace

RobotData::RobotData(const RobotModel& model) : chain(model.chain), X_WP(model.shapes.size()) {
  RequireRobot(model, *this);
  for (const PrimitiveAttachment& a : model.attachments) RequireFrame(model.chain, a.frame);
}

void PrimitivePoses(const RobotModel& model, RobotData& data) {
  RequireRobot(model, data);
  RequireData(model.chain, data.chain);
  RequireKinematics(data.chain, "PrimitivePoses");
  for (size_t i = 0; i < model.attachments.size(); ++i) {
    const PrimitiveAttachment& a = model.attachments[i];
    RequireFrame(model.chain, a.frame);
    const Pose& L = data.chain.X_WF[static_cast<size_t>(a.frame)];
    Pose& P = data.X_WP[i];
    P.translation().noalias() = L.rotation() * a.X_LP.translation();
    P.translation() += L.translation();
    P.rotation().noalias() = L.rotation() * a.X_LP.rotation();
  }
  data.has_primitive_poses = true;
}

void ForwardKinematics(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q) {
  RequireRobot(model, data);
  ForwardKinematics(model.chain, data.chain, q);
  PrimitivePoses(model, data);
}

void PrimitiveJacobian(const RobotModel& model, const RobotData& data, int i, Eigen::Ref<Matrix6Xd> J) {
  RequireRobot(model, data);
  if (i < 0 || i >= model.num_primitives()) {
    ThrowInputError({}, "primitive must be in [0, " + std::to_string(model.num_primitives()) + "), got " + std::to_string(i));
  }
  const PrimitiveAttachment& a = model.attachments[static_cast<size_t>(i)];
  RequireData(model.chain, data.chain);
  RequireKinematics(data.chain, "PrimitiveJacobian");
  RequireFrame(model.chain, a.frame);
  const Eigen::Vector3d p_W = data.chain.X_WF[static_cast<size_t>(a.frame)].ToWorld(a.X_LP.translation());
  PointJacobian(model.chain, data.chain, a.frame, p_W, J);
}

}  // namespace tvcbf
