#include "tvcbf/io/urdf_loader.h"

#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

namespace tvcbf::io {
namespace {

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

// Collects urdfdom's error messages (logged through console_bridge) while a
// document is parsed, so they can go into the exception; other messages go
// to the handler that was installed before.
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  explicit CaptureErrors(console_bridge::OutputHandler* previous) : previous_(previous) {}
  void log(const std::string& text, console_bridge::LogLevel level, const char* filename, int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors_ += (errors_.empty() ? "" : "; ") + text;
    } else if (previous_ != nullptr) {
      previous_->log(text, level, filename, line);
    }
  }
  const std::string& errors() const { return errors_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::string errors_;
};

urdf::ModelInterfaceSharedPtr Parse(const std::string& xml, const std::string& source) {
  // console_bridge's handler is process-wide: one capture at a time.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CaptureErrors capture(console_bridge::getOutputHandler());
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string thrown;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = capture.errors();
    if (!thrown.empty()) why += (why.empty() ? "" : "; ") + thrown;
    if (why.empty()) why = "urdfdom rejected it";
    throw UrdfError(source + ": not a valid URDF: " + why);
  }
  return model;
}

Pose ToPose(const urdf::Pose& p) {
  const urdf::Rotation& r = p.rotation;
  const Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  return Pose(Eigen::Vector3d(p.position.x, p.position.y, p.position.z), q.normalized().toRotationMatrix());
}

LinkInertial ToInertial(const urdf::Link& link) {
  LinkInertial I;
  if (!link.inertial) return I;
  const urdf::Inertial& u = *link.inertial;
  const Pose X = ToPose(u.origin);
  Eigen::Matrix3d Ic;
  Ic << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
  I.mass = u.mass;
  I.com = X.translation();
  I.inertia = X.rotation() * Ic * X.rotation().transpose();
  return I;
}

std::string LinkList(const urdf::ModelInterface& model) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::string list;
  for (const auto& l : links) list += (list.empty() ? "" : ", ") + l->name;
  return list;
}

urdf::LinkConstSharedPtr RequireLink(const urdf::ModelInterface& model, const std::string& name, const char* role,
                                     const std::string& source) {
  if (name.empty()) throw UrdfError(source + ": " + role + " must not be empty");
  urdf::LinkConstSharedPtr link = model.getLink(name);
  if (!link) {
    throw UrdfError(source + ": " + role + " " + Quoted(name) + " is not a link of robot " + Quoted(model.getName()) +
                    " (links: " + LinkList(model) + ")");
  }
  return link;
}

// The joints from base to tip, in chain order.
std::vector<urdf::JointConstSharedPtr> PathJoints(const urdf::ModelInterface& model, const std::string& base_link,
                                                  const std::string& tip_link, const std::string& source) {
  const urdf::LinkConstSharedPtr base = RequireLink(model, base_link, "base_link", source);
  std::vector<urdf::JointConstSharedPtr> path;
  // A joint graph with a cycle (urdfdom accepts some) would make either walk
  // endless: a link met twice is an error.
  std::set<std::string> seen;
  auto visit = [&](const urdf::LinkConstSharedPtr& link) {
    if (!seen.insert(link->name).second) {
      throw UrdfError(source + ": the joints form a cycle through link " + Quoted(link->name) + " (not a tree)");
    }
  };
  if (tip_link.empty()) {
    // Follow the only child to a leaf.
    urdf::LinkConstSharedPtr link = base;
    visit(link);
    while (!link->child_joints.empty()) {
      if (link->child_joints.size() > 1) {
        std::string children;
        for (const auto& j : link->child_joints) children += (children.empty() ? "" : ", ") + j->name;
        throw UrdfError(source + ": link " + Quoted(link->name) + " has " + std::to_string(link->child_joints.size()) +
                        " child joints (" + children +
                        "): not a serial chain from base_link " + Quoted(base_link) + "; name a tip_link");
      }
      const urdf::JointConstSharedPtr j = link->child_joints.front();
      path.push_back(j);
      link = model.getLink(j->child_link_name);
      if (!link) throw UrdfError(source + ": joint " + Quoted(j->name) + " has no child link");
      visit(link);
    }
    return path;
  }
  urdf::LinkConstSharedPtr link = RequireLink(model, tip_link, "tip_link", source);
  visit(link);
  while (link->name != base_link) {
    if (!link->parent_joint) {
      throw UrdfError(source + ": tip_link " + Quoted(tip_link) + " is not below base_link " + Quoted(base_link) +
                      " (walking up from the tip reached the root " + Quoted(link->name) + ")");
    }
    path.push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
    if (!link) throw UrdfError(source + ": joint " + Quoted(path.back()->name) + " has no parent link");
    if (link->name != base_link) visit(link);
  }
  return {path.rbegin(), path.rend()};
}

}  // namespace

ChainModel ChainFromUrdfString(const std::string& urdf_xml, const std::string& base_link, const std::string& tip_link,
                               const std::string& source) {
  const urdf::ModelInterfaceSharedPtr model = Parse(urdf_xml, source);
  // Links own their children (shared_ptr): a cyclic joint graph would leak
  // the model. The links' child lists are cleared when we are done.
  struct BreakCycles {
    urdf::ModelInterface* m;
    ~BreakCycles() {
      for (auto& [name, link] : m->links_) {
        if (link) link->child_links.clear();
      }
    }
  } break_cycles{model.get()};
  // No base_link: the URDF's root link.
  const std::string base = base_link.empty() && model->getRoot() ? model->getRoot()->name : base_link;
  const std::vector<urdf::JointConstSharedPtr> path = PathJoints(*model, base, tip_link, source);

  ChainModel chain(base, ToInertial(*model->getLink(base)));
  int parent = 0;
  for (const urdf::JointConstSharedPtr& j : path) {
    const std::string what = source + ": joint " + Quoted(j->name);
    if (j->mimic) throw UrdfError(what + " is a mimic joint (not supported on the chain)");
    const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
    const Pose X_PJ = ToPose(j->parent_to_joint_origin_transform);
    const LinkInertial inertial = ToInertial(*child);
    try {
      switch (j->type) {
        case urdf::Joint::FIXED: parent = chain.AddFixedFrame(child->name, parent, X_PJ, inertial); break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          ChainJoint cj;
          cj.name = j->name;
          cj.type = j->type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
          cj.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
          if (j->limits) {
            if (j->type != urdf::Joint::CONTINUOUS) {
              cj.limits.q_min = j->limits->lower;
              cj.limits.q_max = j->limits->upper;
            }
            // URDF: velocity / effort 0 (or absent) would freeze the joint; reject it.
            cj.limits.v_max = j->limits->velocity;
            cj.limits.effort = j->limits->effort;
          } else if (j->type != urdf::Joint::CONTINUOUS) {
            throw UrdfError(what + " (" + (j->type == urdf::Joint::PRISMATIC ? "prismatic" : "revolute") +
                            ") has no <limit>");
          }
          parent = chain.AddJointFrame(child->name, parent, X_PJ, std::move(cj), inertial);
          break;
        }
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
        case urdf::Joint::UNKNOWN:
        default: {
          const char* type = j->type == urdf::Joint::FLOATING ? "floating"
                             : j->type == urdf::Joint::PLANAR ? "planar"
                                                               : "unknown";
          throw UrdfError(what + " is of type " + type +
                          "; a chain joint must be revolute, continuous, prismatic or fixed");
        }
      }
    } catch (const UrdfError&) {
      throw;
    } catch (const std::invalid_argument& e) {
      throw UrdfError(source + ": " + e.what());
    }
  }
  return chain;
}

ChainModel ChainFromUrdfFile(const std::string& file, const std::string& base_link, const std::string& tip_link) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UrdfError(file + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw UrdfError(file + ": cannot read the file");
  return ChainFromUrdfString(ss.str(), base_link, tip_link, file);
}

}  // namespace tvcbf::io
