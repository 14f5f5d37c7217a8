#include "retarget/robot_model.h"

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <climits>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <unordered_set>

#include "io/error.h"
#include "retarget/urdf_joint_graph.h"

namespace ikeer::retarget {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Collects urdfdom's console_bridge messages while a URDF is parsed, so a parse failure
// becomes an Error that says why (instead of a line on stderr and a bare "parse failed").
// console_bridge's handler is process-global, hence the lock around every parse.
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages_.empty()) messages_ += "; ";
      messages_ += text;
    }
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

std::mutex& ParseMutex() {
  static std::mutex mutex;
  return mutex;
}

Pose<double> ToPose(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  // urdfdom stores the rotation as a unit quaternion built from the rpy attribute.
  const Eigen::Quaterniond quat(r.w, r.x, r.y, r.z);
  return Pose<double>(quat.normalized().toRotationMatrix(),
                      Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
}

Eigen::Matrix3d CrossMatrix(const Eigen::Vector3d& a) {
  Eigen::Matrix3d K;
  K << 0, -a.z(), a.y(),  //
      a.z(), 0, -a.x(),   //
      -a.y(), a.x(), 0;
  return K;
}

// Mass, centre of mass (in B) and inertia about it (in B) of one link placed at X_BL.
struct LinkInertial {
  double mass = 0.0;
  Eigen::Vector3d p_BLcm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_LLcm_B = Eigen::Matrix3d::Zero();
};

LinkInertial InertialInBody(const urdf::Inertial& inertial, const Pose<double>& X_BL) {
  // URDF: the inertia tensor is about the inertial origin C, in C's axes.
  const Pose<double> X_BC = X_BL * ToPose(inertial.origin);
  Eigen::Matrix3d I_C_C;
  I_C_C << inertial.ixx, inertial.ixy, inertial.ixz,  //
      inertial.ixy, inertial.iyy, inertial.iyz,       //
      inertial.ixz, inertial.iyz, inertial.izz;
  LinkInertial out;
  out.mass = inertial.mass;
  out.p_BLcm = X_BC.p;
  out.I_LLcm_B = X_BC.R * I_C_C * X_BC.R.transpose();
  return out;
}

}  // namespace

// Builds a RobotModel from a parsed urdfdom model. A class (a friend of RobotModel) rather
// than free functions so the steps can fill the model's private members directly.
class RobotModelBuilder {
 public:
  RobotModelBuilder(const urdf::ModelInterface& urdf, const std::string& source,
                    const RobotModelOptions& options)
      : urdf_(urdf), source_(source), options_(options) {}

  RobotModel Build() {
    model_.name_ = urdf_.getName();
    model_.source_ = source_;
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    Check(root != nullptr, "URDF " + source_ + ": the robot has no root link");
    if (!options_.root_link.empty()) {
      Check(urdf_.getLink(options_.root_link) != nullptr,
            "URDF " + source_ + ": root link '" + options_.root_link +
                "' is not a link of robot '" + model_.name_ + "'");
      Check(options_.root_link == root->name,
            "URDF " + source_ + ": root link '" + options_.root_link +
                "' is not the URDF's root link '" + root->name +
                "' (the floating base must be the root of the tree)");
    }
    AssignQIndices();
    RobotModel::Body root_body;
    root_body.link = root->name;
    model_.bodies_.push_back(root_body);
    body_inertials_.emplace_back();
    AddLink(*root, /*body=*/0, Pose<double>::Identity());
    FinishInertials();
    FinishJoints();
    AddPoints();
    return std::move(model_);
  }

 private:
  static bool IsMovable(int type) {
    return type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS;
  }

  std::string JointError(const urdf::Joint& joint, const std::string& problem) const {
    return "URDF " + source_ + ": joint '" + joint.name + "' " + problem;
  }

  void CheckJointSupported(const urdf::Joint& joint) const {
    switch (joint.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::FIXED:
        break;
      case urdf::Joint::PRISMATIC:
        throw Error(JointError(joint,
                               "is prismatic; RobotModel supports revolute, continuous "
                               "and fixed joints"));
      case urdf::Joint::FLOATING:
        throw Error(JointError(joint,
                               "is floating; the floating base is implicit (the root "
                               "link), remove the joint and its world link"));
      case urdf::Joint::PLANAR:
        throw Error(JointError(joint,
                               "is planar; RobotModel supports revolute, continuous and "
                               "fixed joints"));
      default:
        throw Error(JointError(joint, "has an unknown type"));
    }
    Check(joint.mimic == nullptr, JointError(joint,
                                             "is a mimic joint, which RobotModel does "
                                             "not support"));
  }

  // q order: the configured joint order, or (when none is given) discovery order below.
  void AssignQIndices() {
    std::unordered_set<std::string> movable;
    for (const auto& [name, joint] : urdf_.joints_) {
      CheckJointSupported(*joint);
      if (IsMovable(joint->type)) movable.insert(name);
    }
    if (options_.joint_order.empty()) return;
    for (size_t i = 0; i < options_.joint_order.size(); ++i) {
      const std::string& name = options_.joint_order[i];
      const urdf::JointConstSharedPtr joint = urdf_.getJoint(name);
      Check(joint != nullptr, "URDF " + source_ + ": joint '" + name + "' (joint order entry " +
                                  std::to_string(i) + ") is not a joint of robot '" +
                                  urdf_.getName() + "'");
      Check(IsMovable(joint->type), JointError(*joint, "(joint order entry " + std::to_string(i) +
                                                           ") is fixed; list only movable joints"));
      Check(q_of_joint_.emplace(name, static_cast<int>(i)).second,
            "URDF " + source_ + ": joint '" + name + "' is listed twice in the joint order");
    }
    for (const std::string& name : movable) {
      Check(q_of_joint_.count(name) > 0, "URDF " + source_ + ": movable joint '" + name +
                                             "' is missing from the joint order (every movable "
                                             "joint must have an entry in q)");
    }
  }

  // Smallest q index in the subtree below `link` (INT_MAX if none yet known), so bodies are
  // discovered in q order wherever the tree allows it (for the G1 the body order is then
  // exactly the SDK order).
  int MinQInSubtree(const urdf::Link& link) const {
    int best = INT_MAX;
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const auto it = q_of_joint_.find(joint->name);
      if (it != q_of_joint_.end()) best = std::min(best, it->second);
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      if (child != nullptr) best = std::min(best, MinQInSubtree(*child));
    }
    return best;
  }

  // Adds `link` as a frame of `body` at X_BL, folds its inertial in, then walks its children.
  void AddLink(const urdf::Link& link, int body, const Pose<double>& X_BL) {
    const int frame_index = static_cast<int>(model_.frames_.size());
    Check(model_.frame_ids_.emplace(link.name, frame_index).second,
          "URDF " + source_ + ": link '" + link.name + "' appears twice");
    model_.frames_.push_back({link.name, body, X_BL});
    if (link.inertial != nullptr) {
      Check(link.inertial->mass >= 0.0,
            "URDF " + source_ + ": link '" + link.name + "' has a negative mass");
      body_inertials_[body].push_back(InertialInBody(*link.inertial, X_BL));
    }

    std::vector<std::pair<int, urdf::JointConstSharedPtr>> children;
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      Check(child != nullptr,
            JointError(*joint, "has an unknown child link '" + joint->child_link_name + "'"));
      int key = MinQInSubtree(*child);
      const auto it = q_of_joint_.find(joint->name);
      if (it != q_of_joint_.end()) key = std::min(key, it->second);
      children.emplace_back(key, joint);
    }
    std::stable_sort(children.begin(), children.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });

    for (const auto& [key, joint] : children) {
      const urdf::Link& child = *urdf_.getLink(joint->child_link_name);
      const Pose<double> X_LJ = ToPose(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        AddLink(child, body, X_BL * X_LJ);
        continue;
      }
      AddBody(*joint, body, X_BL * X_LJ);
      AddLink(child, model_.num_bodies() - 1, Pose<double>::Identity());
    }
  }

  void AddBody(const urdf::Joint& joint, int parent, const Pose<double>& X_PJ) {
    RobotModel::Body body;
    body.link = joint.child_link_name;
    body.joint = joint.name;
    body.parent = parent;
    const auto it = q_of_joint_.find(joint.name);
    if (it != q_of_joint_.end()) {
      body.q_index = it->second;
    } else {  // no configured order: discovery order
      body.q_index = next_q_++;
      q_of_joint_.emplace(joint.name, body.q_index);
    }
    body.X_PJ = X_PJ;
    const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    Check(axis.norm() > 1e-9, JointError(joint, "has a zero axis"));
    body.axis_J = axis.normalized();
    const Eigen::Matrix3d K = CrossMatrix(body.axis_J);
    body.A = X_PJ.R;
    body.B = X_PJ.R * K;
    body.C = X_PJ.R * K * K;

    RobotModel::Joint info;
    info.name = joint.name;
    info.body = model_.num_bodies();
    if (joint.type == urdf::Joint::CONTINUOUS) {
      info.lower = -kInf;
      info.upper = kInf;
    } else {
      Check(joint.limits != nullptr, JointError(joint, "is revolute but has no <limit>"));
      info.lower = joint.limits->lower;
      info.upper = joint.limits->upper;
      Check(info.lower <= info.upper, JointError(joint, "has lower limit > upper limit"));
    }
    info.velocity = kInf;
    info.effort = kInf;
    if (joint.limits != nullptr) {
      if (joint.limits->velocity > 0.0) info.velocity = joint.limits->velocity;
      if (joint.limits->effort > 0.0) info.effort = joint.limits->effort;
    }
    joint_infos_.emplace_back(body.q_index, info);

    model_.bodies_.push_back(body);
    body_inertials_.emplace_back();
  }

  // Merges each body's link inertials: masses add, the CoM is the mass-weighted mean, and
  // each inertia moves to the common CoM by the parallel-axis theorem.
  void FinishInertials() {
    model_.total_mass_ = 0.0;
    for (int b = 0; b < model_.num_bodies(); ++b) {
      RobotModel::Body& body = model_.bodies_[b];
      double mass = 0.0;
      Eigen::Vector3d moment = Eigen::Vector3d::Zero();
      for (const LinkInertial& li : body_inertials_[b]) {
        mass += li.mass;
        moment += li.mass * li.p_BLcm;
      }
      body.mass = mass;
      body.p_BBcm = mass > 0.0 ? Eigen::Vector3d(moment / mass) : Eigen::Vector3d::Zero();
      body.I_BBcm_B.setZero();
      for (const LinkInertial& li : body_inertials_[b]) {
        const Eigen::Vector3d d = li.p_BLcm - body.p_BBcm;
        body.I_BBcm_B += li.I_LLcm_B + li.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                  d * d.transpose());
      }
      model_.total_mass_ += mass;
    }
  }

  void FinishJoints() {
    const int nq = static_cast<int>(joint_infos_.size());
    model_.joints_.resize(nq);
    for (const auto& [q_index, info] : joint_infos_) {
      model_.joints_[q_index] = info;
      model_.joint_ids_.emplace(info.name, q_index);
    }
  }

  void AddPoints() {
    for (const NamedPoint& np : options_.points) {
      const auto frame = model_.frame_ids_.find(np.link);
      Check(frame != model_.frame_ids_.end(),
            "URDF " + source_ + ": point '" + np.name + "' is attached to link '" + np.link +
                "', which robot '" + model_.name_ + "' does not have");
      const int index = model_.num_points();
      Check(model_.point_ids_.emplace(np.name, index).second,
            "URDF " + source_ + ": point '" + np.name + "' is declared twice");
      const RobotModel::Frame& f = model_.frames_[frame->second];
      RobotModel::Point point;
      point.name = np.name;
      point.link = np.link;
      point.body = f.body;
      point.p_BP = f.X_BF * np.p_LP;
      model_.points_.push_back(point);
    }
  }

  const urdf::ModelInterface& urdf_;
  const std::string source_;
  const RobotModelOptions& options_;
  RobotModel model_;
  std::unordered_map<std::string, int> q_of_joint_;
  int next_q_ = 0;
  std::vector<std::vector<LinkInertial>> body_inertials_;  // per body, its links' inertials
  std::vector<std::pair<int, RobotModel::Joint>> joint_infos_;
};

RobotModel RobotModel::FromUrdfFile(const std::string& path, const RobotModelOptions& options) {
  std::ifstream in(path, std::ios::binary);
  Check(static_cast<bool>(in), "URDF " + path + ": cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return FromUrdfString(ss.str(), path, options);
}

RobotModel RobotModel::FromUrdfString(const std::string& urdf_xml, const std::string& source_name,
                                      const RobotModelOptions& options) {
  CheckUrdfJointGraph(urdf_xml, source_name);  // before urdfdom, which leaks on loops
  urdf::ModelInterfaceSharedPtr urdf;
  std::string parser_messages;
  {
    const std::lock_guard<std::mutex> lock(ParseMutex());
    CapturingOutputHandler handler;
    console_bridge::useOutputHandler(&handler);
    try {
      urdf = urdf::parseURDF(urdf_xml);
    } catch (const std::exception& e) {
      parser_messages = e.what();
    }
    console_bridge::restorePreviousOutputHandler();
    if (parser_messages.empty()) parser_messages = handler.messages();
  }
  Check(urdf != nullptr, "URDF " + source_name + ": urdfdom cannot parse it" +
                             (parser_messages.empty() ? "" : ": " + parser_messages));
  return RobotModelBuilder(*urdf, source_name, options).Build();
}

int RobotModel::JointIndex(const std::string& joint_name) const {
  const auto it = joint_ids_.find(joint_name);
  Check(it != joint_ids_.end(),
        "robot '" + name_ + "' (" + source_ + ") has no movable joint '" + joint_name + "'");
  return it->second;
}

int RobotModel::FrameIndex(const std::string& link_name) const {
  const auto it = frame_ids_.find(link_name);
  Check(it != frame_ids_.end(),
        "robot '" + name_ + "' (" + source_ + ") has no link/frame '" + link_name + "'");
  return it->second;
}

int RobotModel::PointIndex(const std::string& point_name) const {
  const auto it = point_ids_.find(point_name);
  Check(it != point_ids_.end(),
        "robot '" + name_ + "' (" + source_ + ") has no named point '" + point_name + "'");
  return it->second;
}

std::vector<std::string> RobotModel::joint_names() const {
  std::vector<std::string> names;
  names.reserve(joints_.size());
  for (const Joint& j : joints_) names.push_back(j.name);
  return names;
}

namespace {
template <typename Get>
Eigen::VectorXd Collect(const std::vector<RobotModel::Joint>& joints, Get get) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(joints.size()));
  for (size_t i = 0; i < joints.size(); ++i) v(static_cast<Eigen::Index>(i)) = get(joints[i]);
  return v;
}
}  // namespace

Eigen::VectorXd RobotModel::lower_limits() const {
  return Collect(joints_, [](const Joint& j) { return j.lower; });
}
Eigen::VectorXd RobotModel::upper_limits() const {
  return Collect(joints_, [](const Joint& j) { return j.upper; });
}
Eigen::VectorXd RobotModel::velocity_limits() const {
  return Collect(joints_, [](const Joint& j) { return j.velocity; });
}
Eigen::VectorXd RobotModel::effort_limits() const {
  return Collect(joints_, [](const Joint& j) { return j.effort; });
}

}  // namespace ikeer::retarget
