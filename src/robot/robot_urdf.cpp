// Reading a serial chain from a URDF file with urdfdom (docs/robot.md,
// "URDF"): well-formedness by TinyXML (urdfdom's own XML reader, for the line
// and column of a syntax error), the model by urdf::parseURDF with
// console_bridge's output captured (the library never prints), then the chain
// selection, the merging of fixed joints, and a general RobotModel.
#include "dynkern/robot/robot_urdf.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <set>

#include "dynkern/core/error.hpp"
#include "robot/chain.hpp"

namespace dynkern {

namespace {

// Collects urdfdom's error messages instead of printing them. console_bridge's
// handler is process-wide: one parse at a time swaps it in.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

urdf::ModelInterfaceSharedPtr parse_model(const std::string& text, const std::string& source) {
  {
    TiXmlDocument doc;
    doc.Parse(text.c_str());
    if (doc.Error()) {
      throw DataError(source + ": not valid XML: line " + std::to_string(doc.ErrorRow()) + ", column " +
                      std::to_string(doc.ErrorCol()) + ": " + doc.ErrorDesc());
    }
  }
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  CapturedLog capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string thrown;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = !thrown.empty() ? thrown : capture.first_error;
    if (why.empty()) why = "urdfdom could not read it";
    throw DataError(source + ": not a valid URDF: " + why);
  }
  return model;
}

// A rigid transform with an exactness flag: identity until something is composed.
struct Transform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  bool identity = true;

  Transform then(const Pose& p) const {
    if (identity) return {p.rotation(), p.translation(), false};
    return {rotation * p.rotation(), rotation * p.translation() + translation, false};
  }
};

Pose pose_of(const urdf::Pose& p) {
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  p.rotation.getRPY(roll, pitch, yaw);
  return Pose::from_xyz_rpy({p.position.x, p.position.y, p.position.z}, {roll, pitch, yaw});
}

bool movable(const urdf::Joint& j) { return j.type != urdf::Joint::FIXED; }

// Sums the mass properties of the links merged into one movable link, in
// that link's frame; one contributor is taken as it is (bit-exact values).
class InertialSum {
 public:
  void add(const urdf::Link& link, const Transform& t) {
    const urdf::InertialSharedPtr& in = link.inertial;
    if (!in) return;
    Inertial part;
    part.mass = in->mass;
    Eigen::Matrix3d ic;
    ic << in->ixx, in->ixy, in->ixz, in->ixy, in->iyy, in->iyz, in->ixz, in->iyz, in->izz;
    const Pose frame = pose_of(in->origin);
    part.com = frame.translation();
    part.inertia = frame.rpy().isZero(0.0) ? ic : Eigen::Matrix3d(frame.rotation() * ic * frame.rotation().transpose());
    if (!t.identity) {
      part.com = t.rotation * part.com + t.translation;
      part.inertia = t.rotation * part.inertia * t.rotation.transpose();
    }
    if (part.mass == 0.0 && part.inertia.isZero(0.0)) return;
    ++count_;
    single_ = part;
    double pi[kLinkParameters];
    detail::standard_parameters(part, pi);
    for (int k = 0; k < kLinkParameters; ++k) sum_[k] += pi[k];
  }

  Inertial result() const { return count_ == 1 ? single_ : count_ == 0 ? Inertial{} : detail::inertial_of_parameters(sum_); }

 private:
  int count_ = 0;
  Inertial single_;
  double sum_[kLinkParameters] = {};
};

class ChainReader {
 public:
  ChainReader(const urdf::ModelInterface& model, std::string source) : model_(model), source_(std::move(source)) {
    check_single_parents();
  }

  RobotModel read(const ChainSelection& selection) {
    const urdf::Link& base = link_named(selection.base_link.empty() ? model_.getRoot()->name : selection.base_link,
                                        selection.base_link.empty() ? "root link" : "base link");
    check_acyclic(base, {});
    const urdf::Link& tip = selection.tip_link.empty() ? default_tip(base) : link_named(selection.tip_link, "tip link");
    const std::vector<const urdf::Joint*> path = path_to(base, tip);
    std::vector<Joint> joints;
    Transform to_link;  // current link in the frame of the last movable link (or the base)
    InertialSum inertial;
    for (const urdf::Joint* j : path) {
      check_supported(*j);
      const urdf::Link& child = link_named(j->child_link_name, "child link");
      const Pose origin = pose_of(j->parent_to_joint_origin_transform);
      if (movable(*j)) {
        if (!joints.empty()) joints.back().inertial = inertial.result();
        joints.push_back(joint_of(*j, to_link.identity ? origin : pose_from(to_link.then(origin))));
        to_link = Transform{};
        inertial = InertialSum{};
      } else {
        to_link = to_link.then(origin);
      }
      if (joints.empty()) continue;  // inboard of the first movable joint: part of the base
      inertial.add(child, to_link);
      add_fixed_subtrees(child, to_link, path, inertial);
    }
    if (joints.empty()) {
      fail("chain '" + base.name + "' -> '" + tip.name + "' has no movable joints (revolute, continuous or prismatic)");
    }
    joints.back().inertial = inertial.result();
    try {
      RobotModel robot(std::move(joints), RobotModel::standard_gravity(), InertialCheck::None);
      robot.set_base_link(base.name);
      return robot;
    } catch (const InvalidArgument& e) {
      fail(e.what());
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw DataError(source_ + ": " + what); }

  // A composed origin through its rpy, so that the pose is exactly what a
  // file holding its xyz and rpy reads back (URDF → JSON → robot is exact).
  static Pose pose_from(const Transform& t) {
    return Pose::from_xyz_rpy(t.translation, Pose::from_rotation(t.rotation, t.translation).rpy());
  }

  const urdf::Link& link_named(const std::string& name, const char* role) const {
    const urdf::LinkConstSharedPtr link = model_.getLink(name);
    if (!link) {
      std::string names;
      int shown = 0;
      for (const auto& [n, l] : model_.links_) {
        if (shown++ == 20) {
          names += ", ...";
          break;
        }
        names += (names.empty() ? "" : ", ") + n;
      }
      fail(std::string(role) + " '" + name + "' not found (links: " + names + ")");
    }
    return *link;
  }

  // urdfdom keeps the last parent of a link that has several: find them all.
  void check_single_parents() const {
    std::map<std::string, std::string> parent_joint;
    for (const auto& [name, joint] : model_.joints_) {
      const auto [it, fresh] = parent_joint.emplace(joint->child_link_name, name);
      if (!fresh) {
        fail("closed loop: link '" + joint->child_link_name + "' is the child of joints '" + it->second + "' and '" +
             name + "' (only trees are supported)");
      }
    }
  }

  void check_acyclic(const urdf::Link& link, std::set<std::string> above) const {
    if (!above.insert(link.name).second) fail("closed loop through link '" + link.name + "'");
    for (const urdf::LinkSharedPtr& c : link.child_links) check_acyclic(*c, above);
  }

  bool has_movable(const urdf::Link& link) const {
    for (const urdf::JointSharedPtr& j : link.child_joints) {
      if (movable(*j) || has_movable(link_named(j->child_link_name, "child link"))) return true;
    }
    return false;
  }

  // Leaves below `link` reached through at least one movable joint.
  void movable_leaves(const urdf::Link& link, bool moved, std::vector<std::string>& out) const {
    if (link.child_joints.empty() && moved) out.push_back(link.name);
    for (const urdf::JointSharedPtr& j : link.child_joints) {
      movable_leaves(link_named(j->child_link_name, "child link"), moved || movable(*j), out);
    }
  }

  const urdf::Link& default_tip(const urdf::Link& base) const {
    const urdf::Link* at = &base;
    for (;;) {
      std::vector<const urdf::Link*> branches;
      for (const urdf::JointSharedPtr& j : at->child_joints) {
        const urdf::Link& child = link_named(j->child_link_name, "child link");
        if (movable(*j) || has_movable(child)) branches.push_back(&child);
      }
      if (branches.empty()) return *at;
      if (branches.size() > 1) {
        std::vector<std::string> tips;
        movable_leaves(*at, false, tips);
        std::string list;
        for (const std::string& t : tips) list += (list.empty() ? "" : ", ") + t;
        fail("the tree branches at link '" + at->name + "' into several chains: choose one with a tip link (candidate tips: " +
             list + ")");
      }
      at = branches.front();
    }
  }

  std::vector<const urdf::Joint*> path_to(const urdf::Link& base, const urdf::Link& tip) const {
    std::vector<const urdf::Joint*> path;
    const urdf::Link* at = &tip;
    while (at != &base) {
      const urdf::JointSharedPtr& j = at->parent_joint;
      if (!j) fail("tip link '" + tip.name + "' is not below base link '" + base.name + "'");
      path.push_back(j.get());
      at = &link_named(j->parent_link_name, "parent link");
    }
    return {path.rbegin(), path.rend()};
  }

  void check_supported(const urdf::Joint& j) const {
    const char* type = nullptr;
    switch (j.type) {
      case urdf::Joint::FLOATING:
        type = "floating";
        break;
      case urdf::Joint::PLANAR:
        type = "planar";
        break;
      case urdf::Joint::UNKNOWN:
        type = "unknown";
        break;
      default:
        break;
    }
    if (type != nullptr) {
      fail("joint '" + j.name + "': type '" + type +
           "' is not supported (only revolute, continuous, prismatic and fixed joints)");
    }
    if (j.mimic) fail("joint '" + j.name + "': mimic joints are not supported");
  }

  // Fixed-only subtrees hanging off `link` (not on the path) merge into it.
  void add_fixed_subtrees(const urdf::Link& link, const Transform& to_link, const std::vector<const urdf::Joint*>& path,
                          InertialSum& sum) const {
    for (const urdf::JointSharedPtr& j : link.child_joints) {
      if (std::find(path.begin(), path.end(), j.get()) != path.end()) continue;
      const urdf::Link& child = link_named(j->child_link_name, "child link");
      if (movable(*j) || has_movable(child)) continue;  // another chain: not part of this robot
      check_supported(*j);
      const Transform t = to_link.then(pose_of(j->parent_to_joint_origin_transform));
      sum.add(child, t);
      add_fixed_subtrees(child, t, path, sum);
    }
  }

  static Joint joint_of(const urdf::Joint& j, const Pose& origin) {
    Joint out;
    out.name = j.name;
    out.link = j.child_link_name;
    out.type = j.type == urdf::Joint::PRISMATIC ? JointType::Prismatic
               : j.type == urdf::Joint::CONTINUOUS ? JointType::Continuous
                                                   : JointType::Revolute;
    out.origin = origin;
    out.axis = {j.axis.x, j.axis.y, j.axis.z};
    if (j.limits) {
      if (out.type != JointType::Continuous && j.limits->lower < j.limits->upper) {
        out.limits.lower = j.limits->lower;
        out.limits.upper = j.limits->upper;
      }
      if (j.limits->velocity > 0.0) out.limits.velocity = j.limits->velocity;
      if (j.limits->effort > 0.0) out.limits.effort = j.limits->effort;
    }
    if (j.dynamics) {
      out.viscous = j.dynamics->damping;
      out.coulomb = j.dynamics->friction;
    }
    return out;
  }

  const urdf::ModelInterface& model_;
  std::string source_;
};

}  // namespace

RobotModel parse_robot_urdf(std::string_view text, std::string_view source, const ChainSelection& selection) {
  const std::string name(source);
  const urdf::ModelInterfaceSharedPtr model = parse_model(std::string(text), name);
  return ChainReader(*model, name).read(selection);
}

RobotModel load_robot_urdf(const std::string& path, const ChainSelection& selection) {
  return parse_robot_urdf(detail::read_text_file(path), path, selection);
}

}  // namespace dynkern
