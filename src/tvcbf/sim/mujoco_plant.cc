// The MuJoCo 2.2 arm plant (docs/arm.md): the robot model as MJCF (bodies
// from the chain's frames, hinge joints with the URDF limits, the URDF
// inertials, the collision primitives as contact-free geoms), obstacles as
// mocap bodies, 1 kHz physics, and a joint-velocity servo like the real
// robot's: tau = Kp (q_target - q) + Kd (qdot_cmd - qdot) + qfrc_bias
// (gravity and Coriolis compensation), clamped to the effort limits, with
// q_target integrating the command. Contacts are disabled: collisions are
// judged by FCL on the true poses, as for the kinematic plant.
#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "tvcbf/sim/arm_sim.h"

namespace tvcbf::sim {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(17);
  os << v.x() << " " << v.y() << " " << v.z();
  return os.str();
}

std::string Quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  std::ostringstream os;
  os.precision(17);
  os << q.w() << " " << q.x() << " " << q.y() << " " << q.z();
  return os.str();
}

// A primitive as a (visual, contact-free) MJCF geom, or "" when MuJoCo has no such shape.
std::string Geom(const Shape& s, const Pose& X, const char* rgba, const std::string& mesh = "") {
  std::ostringstream os;
  os.precision(17);
  const std::string place = "pos=\"" + Vec(X.translation()) + "\" quat=\"" + Quat(X.rotation()) + "\"";
  // MuJoCo capsules and cylinders lie along their z axis; ours along body x.
  Eigen::Matrix3d R_x_to_z;
  R_x_to_z << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // maps body z to body x: columns are the images of x, y, z
  const std::string place_x = "pos=\"" + Vec(X.translation()) + "\" quat=\"" + Quat(X.rotation() * R_x_to_z) + "\"";
  switch (s.type()) {
    case ShapeType::kSphere:
      os << "<geom type=\"sphere\" size=\"" << s.radius() << "\" " << place;
      break;
    case ShapeType::kCapsule:
      os << "<geom type=\"capsule\" size=\"" << s.radius() << " " << 0.5 * s.length() << "\" " << place_x;
      break;
    case ShapeType::kCylinder:
      os << "<geom type=\"cylinder\" size=\"" << s.radius() << " " << 0.5 * s.length() << "\" " << place_x;
      break;
    case ShapeType::kBox:
      os << "<geom type=\"box\" size=\"" << Vec(s.half_size()) << "\" " << place;
      break;
    case ShapeType::kPolytope:  // a mesh asset of its vertices (MjcfMeshAssets); MuJoCo uses their hull
      if (mesh.empty()) return "";
      os << "<geom type=\"mesh\" mesh=\"" << mesh << "\" " << place;
      break;
    default:
      return "";
  }
  os << " contype=\"0\" conaffinity=\"0\" mass=\"0\" rgba=\"" << rgba << "\"/>\n";
  return os.str();
}

std::string Mjcf(const Scenario& s) {
  const RobotModel& m = *s.arm.model;
  const ChainModel& c = m.chain;
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"tvcbf_arm\">\n"
    << "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "<option timestep=\"" << s.dt / s.plant_substeps << "\" integrator=\"Euler\"/>\n";
  // Polytope primitives (mesh hulls): mesh assets of their vertices.
  x << "<asset>\n";
  auto mesh_asset = [&x](const Shape& shape, const std::string& name) {
    if (shape.type() != ShapeType::kPolytope) return std::string();
    x << "<mesh name=\"" << name << "\" vertex=\"";
    for (const Eigen::Vector3d& v : shape.vertices()) x << Vec(v) << " ";
    x << "\"/>\n";
    return name;
  };
  std::vector<std::string> robot_mesh(m.num_primitives());
  for (int i = 0; i < m.num_primitives(); ++i) robot_mesh[i] = mesh_asset(m.shapes[i], "robot_prim" + std::to_string(i));
  std::vector<std::vector<std::string>> obstacle_mesh(s.obstacles.size());
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    for (size_t l = 0; l < s.obstacles[j].shapes.size(); ++l) {
      obstacle_mesh[j].push_back(mesh_asset(s.obstacles[j].shapes[l], "obstacle" + std::to_string(j) + "_prim" + std::to_string(l)));
    }
  }
  x << "</asset>\n<worldbody>\n";
  // Frames as nested bodies (the chain is a tree: fixed frames may branch).
  std::vector<std::vector<int>> children(c.num_frames());
  for (int f = 1; f < c.num_frames(); ++f) children[c.frame(f).parent].push_back(f);
  std::vector<std::vector<int>> prims(c.num_frames());
  for (int i = 0; i < m.num_primitives(); ++i) prims[m.attachments[i].frame].push_back(i);
  std::function<void(int)> body = [&](int f) {
    const ChainFrame& fr = c.frame(f);
    const Pose X = f == 0 ? c.base_pose() : fr.X_PJ;
    x << "<body name=\"" << fr.name << "\" pos=\"" << Vec(X.translation()) << "\" quat=\"" << Quat(X.rotation()) << "\">\n";
    if (fr.inertial.mass > 0) {
      const Eigen::Matrix3d& I = fr.inertial.inertia;
      x << "<inertial pos=\"" << Vec(fr.inertial.com) << "\" mass=\"" << fr.inertial.mass << "\" fullinertia=\"" << I(0, 0)
        << " " << I(1, 1) << " " << I(2, 2) << " " << I(0, 1) << " " << I(0, 2) << " " << I(1, 2) << "\"/>\n";
    }
    if (fr.joint >= 0) {
      const ChainJoint& j = c.joint(fr.joint);
      x << "<joint name=\"" << j.name << "\" type=\"" << (j.type == JointType::kRevolute ? "hinge" : "slide")
        << "\" axis=\"" << Vec(j.axis) << "\" armature=\"0.1\" damping=\"0.1\"";
      if (std::isfinite(j.limits.q_min) && std::isfinite(j.limits.q_max)) {
        x << " limited=\"true\" range=\"" << j.limits.q_min << " " << j.limits.q_max << "\"";
      }
      x << "/>\n";
    }
    for (int i : prims[f]) x << Geom(m.shapes[i], m.attachments[i].X_LP, "0.3 0.5 0.9 0.6", robot_mesh[i]);
    for (int ch : children[f]) body(ch);
    x << "</body>\n";
  };
  body(0);
  for (size_t j = 0; j < s.obstacles.size(); ++j) {
    x << "<body name=\"obstacle" << j << "\" mocap=\"true\">\n";
    const ObstacleSpec& o = s.obstacles[j];
    for (size_t l = 0; l < o.shapes.size(); ++l) {
      x << Geom(o.shapes[l], o.X_OP.empty() ? Pose() : o.X_OP[l], "0.9 0.5 0.2 0.6", obstacle_mesh[j][l]);
    }
    x << "</body>\n";
  }
  x << "</worldbody>\n</mujoco>\n";
  return x.str();
}

class MujocoArmPlant final : public ArmPlant {
 public:
  explicit MujocoArmPlant(const Scenario& s) : n_(s.arm.model->chain.nq()) {
    const std::string xml = Mjcf(s);
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    if (mj_makeEmptyFileVFS(&vfs, "tvcbf_arm.xml", static_cast<int>(xml.size())) != 0) {
      throw std::runtime_error("mujoco: cannot create the in-memory model file");
    }
    const int idx = mj_findFileVFS(&vfs, "tvcbf_arm.xml");
    std::memcpy(vfs.filedata[idx], xml.data(), xml.size());
    char err[1000] = "";
    m_ = mj_loadXML("tvcbf_arm.xml", &vfs, err, sizeof(err));
    mj_deleteVFS(&vfs);
    if (!m_) throw std::runtime_error(std::string("mujoco: the generated model does not load: ") + err);
    if (m_->nv != n_) throw std::runtime_error("mujoco: the model has " + std::to_string(m_->nv) + " dofs, expected " + std::to_string(n_));
    d_ = mj_makeData(m_);
    for (int i = 0; i < n_; ++i) d_->qpos[i] = s.arm.q0[i];
    mj_forward(m_, d_);
    q_ = s.arm.q0;
    qdot_ = Eigen::VectorXd::Zero(n_);
    target_ = s.arm.q0;
    kp_ = s.arm.servo_kp;
    kd_ = s.arm.servo_kd;
    effort_ = s.arm.model->chain.EffortLimits();
  }
  ~MujocoArmPlant() override {
    if (d_) mj_deleteData(d_);
    if (m_) mj_deleteModel(m_);
  }
  MujocoArmPlant(const MujocoArmPlant&) = delete;
  MujocoArmPlant& operator=(const MujocoArmPlant&) = delete;

  void SetObstacles(const std::vector<MotionState>& truth) override {
    for (int j = 0; j < m_->nmocap && j < static_cast<int>(truth.size()); ++j) {
      const Eigen::Quaterniond q(truth[j].X_WO.rotation());
      for (int k = 0; k < 3; ++k) d_->mocap_pos[3 * j + k] = truth[j].X_WO.translation()[k];
      d_->mocap_quat[4 * j + 0] = q.w();
      d_->mocap_quat[4 * j + 1] = q.x();
      d_->mocap_quat[4 * j + 2] = q.y();
      d_->mocap_quat[4 * j + 3] = q.z();
    }
  }

  void Step(double h, const Eigen::VectorXd& u) override {
    mj_step1(m_, d_);  // positions, velocities, qfrc_bias
    for (int i = 0; i < n_; ++i) {
      target_[i] += h * u[i];
      double tau = kp_[i] * (target_[i] - d_->qpos[i]) + kd_[i] * (u[i] - d_->qvel[i]) + d_->qfrc_bias[i];
      if (std::isfinite(effort_[i])) tau = std::clamp(tau, -effort_[i], effort_[i]);
      d_->qfrc_applied[i] = tau;
    }
    mj_step2(m_, d_);
    for (int i = 0; i < n_; ++i) {
      q_[i] = d_->qpos[i];
      qdot_[i] = d_->qvel[i];
    }
    if (!q_.allFinite() || !qdot_.allFinite()) throw std::runtime_error("mujoco: the simulation diverged (non-finite state)");
  }
  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qdot() const override { return qdot_; }

 private:
  int n_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  Eigen::VectorXd q_, qdot_, target_, kp_, kd_, effort_;
};

}  // namespace

bool HaveMujoco() { return true; }

std::unique_ptr<ArmPlant> MakeMujocoArmPlant(const Scenario& s) { return std::make_unique<MujocoArmPlant>(WithDefaults(s)); }

std::string MujocoModelXml(const Scenario& s) { return Mjcf(s); }

}  // namespace tvcbf::sim

namespace tvcbf::sim {

namespace {

mjModel* LoadModel(const Scenario& s) {
  const std::string xml = Mjcf(s);
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "tvcbf_arm.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, "tvcbf_arm.xml")], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = mj_loadXML("tvcbf_arm.xml", &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("mujoco: ") + err);
  return m;
}

}  // namespace

Eigen::VectorXd MujocoMassMatrixDiagonal(const Scenario& s, const Eigen::VectorXd& q) {
  mjModel* m = LoadModel(s);
  mjData* d = mj_makeData(m);
  for (int i = 0; i < m->nq && i < q.size(); ++i) d->qpos[i] = q[i];
  mj_forward(m, d);
  std::vector<mjtNum> M(static_cast<size_t>(m->nv) * m->nv);
  mj_fullM(m, M.data(), d->qM);
  Eigen::VectorXd diag(m->nv);
  for (int i = 0; i < m->nv; ++i) diag[i] = M[static_cast<size_t>(i) * m->nv + i];
  mj_deleteData(d);
  mj_deleteModel(m);
  return diag;
}

std::vector<Pose> MujocoFramePoses(const Scenario& s, const Eigen::VectorXd& q) {
  mjModel* m = LoadModel(s);
  mjData* d = mj_makeData(m);
  for (int i = 0; i < m->nq && i < q.size(); ++i) d->qpos[i] = q[i];
  mj_forward(m, d);
  const ChainModel& c = s.arm.model->chain;
  std::vector<Pose> out;
  for (int f = 0; f < c.num_frames(); ++f) {
    const int b = mj_name2id(m, mjOBJ_BODY, c.frame(f).name.c_str());
    if (b < 0) throw std::runtime_error("mujoco: no body " + c.frame(f).name);
    const Eigen::Quaterniond qb(d->xquat[4 * b], d->xquat[4 * b + 1], d->xquat[4 * b + 2], d->xquat[4 * b + 3]);
    out.emplace_back(Eigen::Vector3d(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]), qb.toRotationMatrix());
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return out;
}

}  // namespace tvcbf::sim
