// Serial-arm kinematics (tvcbf/kinematics/serial_chain.h) and robot files
// (src/tvcbf/io/robot_file.h).

#include <stdexcept>
#include <variant>

#include "common.h"
#include "tvcbf/kinematics/serial_chain.h"
#include "tvcbf/query/robot_scaling.h"
#include "tvcbf/common/check.h"
#include "tvcbf/common/format.h"

namespace tvcbf::python {
namespace {

int FrameArg(const RobotModel& model, const std::variant<int, std::string>& frame) {
  if (const auto* name = std::get_if<std::string>(&frame)) return model.chain.FrameIndex(*name);
  const int f = std::get<int>(frame);
  if (f < 0 || f >= model.chain.num_frames()) {
    throw InputError("frame must be in [0, " + std::to_string(model.chain.num_frames()) + "), got " +
                                std::to_string(f));
  }
  return f;
}

void RequirePoses(bool valid, const char* what) {
  if (!valid) {
    throw std::logic_error(std::string(what) +
                           ": no configuration yet; call tvcbf.forward_kinematics(model, data, q) first");
  }
}

Eigen::MatrixXd AxisRows(const std::vector<Eigen::Vector3d>& v) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) M.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return M;
}

}  // namespace

void BindKinematics(py::module_& m) {
  py::class_<RobotModel> model(m, "RobotModel", R"doc(
A serial chain (frames, joints, limits) with convex collision primitives
attached to its frames. Load one with load_robot(path) (a URDF or a robot
YAML file). Frame 0 is the base, placed in the world at base_pose.
)doc");
  model.def_property_readonly(
      "nq", [](const RobotModel& r) { return r.chain.nq(); }, "Number of joints.");
  model.def_property_readonly(
      "num_frames", [](const RobotModel& r) { return r.chain.num_frames(); }, "Number of frames (base included).");
  model.def_property_readonly("num_primitives", &RobotModel::num_primitives, "Number of collision primitives.");
  model.def_property_readonly(
      "frame_names",
      [](const RobotModel& r) {
        std::vector<std::string> names;
        for (const auto& f : r.chain.frames()) names.push_back(f.name);
        return names;
      },
      "Frame (link) names, by index.");
  model.def_property_readonly(
      "joint_names",
      [](const RobotModel& r) {
        std::vector<std::string> names;
        for (const auto& j : r.chain.joints()) names.push_back(j.name);
        return names;
      },
      "Movable joint names, in chain order.");
  model.def_property_readonly(
      "joint_types",
      [](const RobotModel& r) {
        std::vector<std::string> t;
        for (const auto& j : r.chain.joints()) t.emplace_back(JointTypeName(j.type));
        return t;
      },
      "\"revolute\" or \"prismatic\" per joint.");
  model.def_property_readonly(
      "position_lower_limits", [](const RobotModel& r) { return r.chain.PositionLowerLimits(); }, "q_min (nq,).");
  model.def_property_readonly(
      "position_upper_limits", [](const RobotModel& r) { return r.chain.PositionUpperLimits(); }, "q_max (nq,).");
  model.def_property_readonly(
      "velocity_limits", [](const RobotModel& r) { return r.chain.VelocityLimits(); }, "v_max (nq,).");
  model.def_property_readonly(
      "effort_limits", [](const RobotModel& r) { return r.chain.EffortLimits(); }, "Effort limits (nq,).");
  model.def_property(
      "base_pose", [](const RobotModel& r) { return r.chain.base_pose(); },
      [](RobotModel& r, const Pose& X) { r.chain.set_base_pose(X); },
      "Pose of the base frame in the world (setting it validates: ValueError if not rigid).");
  model.def_property_readonly(
      "shapes", [](const RobotModel& r) { return r.shapes; }, "The primitives' shapes (list[Shape], a copy).");
  model.def_property_readonly(
      "primitive_names",
      [](const RobotModel& r) {
        std::vector<std::string> n;
        for (const auto& a : r.attachments) n.push_back(a.name);
        return n;
      },
      "Primitive names (may be empty strings).");
  model.def_property_readonly(
      "primitive_frames",
      [](const RobotModel& r) {
        std::vector<std::string> n;
        for (const auto& a : r.attachments) n.push_back(r.chain.frame(a.frame).name);
        return n;
      },
      "Name of the frame (link) each primitive is attached to.");
  model.def_property_readonly(
      "primitive_offsets",
      [](const RobotModel& r) {
        std::vector<Pose> X;
        for (const auto& a : r.attachments) X.push_back(a.X_LP);
        return X;
      },
      "X_LP per primitive: its body frame in its link frame (list[Pose]).");
  model.def(
      "frame_index", [](const RobotModel& r, const std::string& name) { return r.chain.FrameIndex(name); },
      py::arg("name"), "Index of the frame named `name`; ValueError listing the frames otherwise.");
  model.def("__repr__", [](const RobotModel& r) {
    return "<RobotModel nq=" + std::to_string(r.chain.nq()) + " frames=" + std::to_string(r.chain.num_frames()) +
           " primitives=" + std::to_string(r.num_primitives()) + ">";
  });
  Copyable(model);

  // load_robot_file, load_robot: robot_io.cc.

  py::class_<RobotData> data(m, "RobotData", R"doc(
Workspace of a RobotModel: the results of the last forward_kinematics
(frame and primitive world poses, the configuration).
)doc");
  data.def(py::init<const RobotModel&>(), py::arg("model"), "RobotData(model), at no configuration yet.");
  data.def_property_readonly(
      "q",
      [](const RobotData& d) -> Eigen::VectorXd {
        RequirePoses(d.chain.has_kinematics, "RobotData.q");
        return d.chain.q;
      },
      "The configuration of the last forward_kinematics (nq,); RuntimeError before the first forward_kinematics.");
  data.def_property_readonly(
      "frame_poses",
      [](const RobotData& d) {
        RequirePoses(d.chain.has_kinematics, "RobotData.frame_poses");
        return d.chain.X_WF;
      },
      "World pose of every frame (list[Pose]); RuntimeError before the first forward_kinematics.");
  data.def_property_readonly(
      "primitive_poses",
      [](const RobotData& d) {
        RequirePoses(d.has_primitive_poses, "RobotData.primitive_poses");
        return d.X_WP;
      },
      "World pose of every primitive (list[Pose]); RuntimeError before the first forward_kinematics.");
  data.def_property_readonly(
      "has_kinematics", [](const RobotData& d) { return d.chain.has_kinematics; },
      "Whether forward_kinematics has run on this data (every query needs it).");
  data.def_property_readonly(
      "joint_axes",
      [](const RobotData& d) {
        RequirePoses(d.chain.has_kinematics, "RobotData.joint_axes");
        return AxisRows(d.chain.axis_W);
      },
      "World axis of every joint (nq, 3); RuntimeError before the first forward_kinematics.");
  Copyable(data);

  m.def(
      "forward_kinematics",
      [](const RobotModel& model, RobotData& data, ArrayLike q) {
        ForwardKinematics(model, data, ToVector(q, "q", model.chain.nq()));
      },
      py::arg("model"), py::arg("data"), py::arg("q"),
      "World pose of every frame and primitive at configuration q (nq,), stored in data. ValueError on a wrong size "
      "or non-finite q, or data made for another model.");
  m.def(
      "primitive_poses",
      [](const RobotModel& model, RobotData& data) {
        PrimitivePoses(model, data);
        return data.X_WP;
      },
      py::arg("model"), py::arg("data"),
      "Recomputes data.primitive_poses from the frame poses of the last forward_kinematics and returns them.");
  m.def(
      "primitive_jacobian",
      [](const RobotModel& model, const RobotData& data, int i) {
        Matrix6Xd J(6, model.chain.nq());
        PrimitiveJacobian(model, data, i, J);
        return Eigen::MatrixXd(J);
      },
      py::arg("model"), py::arg("data"), py::arg("i"),
      "Jacobian (6, nq) of primitive i's origin at the last forward_kinematics: [v; w] = J qdot, v the origin's "
      "velocity, w the angular velocity, world coordinates.");
  m.def(
      "joint_inertia_diagonal",
      [](const RobotModel& model, const RobotData& data) {
        Eigen::VectorXd d(model.chain.nq());
        JointInertiaDiagonal(model.chain, data.chain, d);
        return d;
      },
      py::arg("model"), py::arg("data"), R"doc(
The diagonal of the joint-space inertia matrix at the last forward_kinematics
(nq,): for joint i, the inertia about its axis of every link it moves with
the other joints locked (revolute: kg m^2; prismatic: the moved mass, kg),
from the URDF <inertial> elements (0 for links without one).
)doc");
  m.def(
      "frame_jacobian",
      [](const RobotModel& model, const RobotData& data, const std::variant<int, std::string>& frame) {
        Matrix6Xd J(6, model.chain.nq());
        FrameJacobian(model.chain, data.chain, FrameArg(model, frame), J);
        return Eigen::MatrixXd(J);
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      "Jacobian (6, nq) of a frame's origin (frame: index or name).");
  m.def(
      "point_jacobian",
      [](const RobotModel& model, const RobotData& data, const std::variant<int, std::string>& frame, ArrayLike p_W) {
        Matrix6Xd J(6, model.chain.nq());
        PointJacobian(model.chain, data.chain, FrameArg(model, frame), ToVec3(p_W, "p_W"), J);
        return Eigen::MatrixXd(J);
      },
      py::arg("model"), py::arg("data"), py::arg("frame"), py::arg("p_W"),
      "Jacobian (6, nq) of the world point p_W rigidly attached to `frame` (index or name).");

  py::class_<RobotObstaclePair> pair(m, "RobotObstaclePair", R"doc(
One robot primitive x obstacle pair of compute_robot_scalings: alpha*, h =
alpha* - beta, d alpha*/dq (nq,) = grad_primitive^T J (the chain rule), the
pose gradients of alpha* with respect to the primitive (grad_primitive) and the
obstacle (grad_obstacle), [d/dp, d/dtheta] in the world frame, and the witness
point. dalpha_dq is zero unless ok.
)doc");
  pair.def_readonly("primitive", &RobotObstaclePair::primitive, "Index of the robot primitive.");
  pair.def_readonly("obstacle", &RobotObstaclePair::obstacle, "Index of the obstacle.");
  pair.def_property_readonly(
      "alpha", [](const RobotObstaclePair& p) { return p.result.alpha; }, "alpha*.");
  pair.def_readonly("h", &RobotObstaclePair::h, "alpha* - beta.");
  pair.def_property_readonly(
      "status", [](const RobotObstaclePair& p) { return std::string(ScalingStatusName(p.result.status)); },
      "The solver status (\"solved\", ...).");
  pair.def_property_readonly("ok", [](const RobotObstaclePair& p) { return p.result.ok(); }, "status == 'solved'.");
  pair.def_property_readonly(
      "dalpha_dq", [](const RobotObstaclePair& p) -> Eigen::VectorXd { return p.dalpha_dq; }, "d alpha*/dq (nq,).");
  pair.def_property_readonly(
      "grad_primitive", [](const RobotObstaclePair& p) -> Vector6d { return p.result.grad_A; },
      "d alpha*/d X_WP of the robot primitive (6,).");
  pair.def_property_readonly(
      "grad_obstacle", [](const RobotObstaclePair& p) -> Vector6d { return p.result.grad_B; },
      "d alpha*/d X_WO of the obstacle (6,).");
  pair.def_property_readonly(
      "p_W", [](const RobotObstaclePair& p) -> Eigen::Vector3d { return p.result.p_W; }, "Witness point (world).");
  pair.def("__repr__", [](const RobotObstaclePair& p) {
    return "<RobotObstaclePair primitive=" + std::to_string(p.primitive) + " obstacle=" + std::to_string(p.obstacle) +
           " alpha=" + FormatNumber(p.result.alpha) + " status=" + std::string(ScalingStatusName(p.result.status)) + ">";
  });
  Copyable(pair);

  m.def(
      "compute_robot_scalings",
      [](const RobotModel& model, const RobotData& data, const std::vector<Shape>& obstacles,
         const std::vector<Pose>& poses, double beta, std::optional<ScalingSettings> settings) {
        RobotScalingData out(model, static_cast<int>(obstacles.size()));
        RobotScalingSettings s;
        s.beta = beta;
        if (settings) s.scaling = *settings;
        ComputeRobotScalings(model, data, obstacles, poses, s, out);
        return out.pairs;
      },
      py::arg("model"), py::arg("data"), py::arg("obstacles"), py::arg("poses"), py::arg("beta") = RobotScalingSettings{}.beta,
      py::arg("settings") = py::none(), R"doc(
alpha* of every robot primitive x obstacle pair at the last forward_kinematics
(obstacles[j] at poses[j]), with h = alpha* - beta, d alpha*/dq and the pose
gradients: list[RobotObstaclePair], primitive-major (pairs[i * len(obstacles) + j]).
The C++ ComputeRobotScalings (tvcbf/query/robot_scaling.h) allocates nothing.
RuntimeError before forward_kinematics.
)doc");
  m.def(
      "scaling_joint_gradient",
      [](const RobotModel& model, const RobotData& data, int primitive, ArrayLike grad) {
        Matrix6Xd J(6, model.chain.nq());
        Eigen::VectorXd g(model.chain.nq());
        ScalingJointGradient(model, data, primitive, ToVec6(grad, "grad"), J, g);
        return g;
      },
      py::arg("model"), py::arg("data"), py::arg("primitive"), py::arg("grad"), R"doc(
d alpha*/dq (nq,) = grad^T J for robot primitive `primitive`, grad its pose
gradient (ScalingResult.grad_A when the primitive is compute_scaling's A,
[d/dp, d/dtheta], world frame) and J its primitive_jacobian.
)doc");
}

}  // namespace tvcbf::python
