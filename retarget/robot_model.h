// The robot as a constant kinematic tree, built once from a URDF (through urdfdom) and then
// shared read-only by every thread; the per-thread workspace is `RobotData<T>`
// (retarget/robot_kinematics.h). This is Pinocchio's Model / Data split.
//
//   RobotModelOptions options;
//   options.joint_order = {"left_hip_pitch_joint", ...};   // defines the order of q
//   options.points = {{"left_toe", "left_ankle_roll_link", {0.12, 0, -0.035}}};
//   const RobotModel model = RobotModel::FromUrdfFile("g1_29dof.urdf", options);
//   const int knee = model.FrameIndex("left_knee_link");   // throws Error naming the frame
//
// What the tree holds:
// - Bodies: the root link (index 0, a floating base whose world pose is an FK input) and one
//   body per movable (revolute / continuous) joint, in topological order (a parent's index is
//   always smaller than its children's), so FK is a single forward loop.
// - Links joined by fixed joints are folded into the body they hang from: each URDF link
//   becomes a named frame (body index, X_BF), and its inertial is merged into that body's
//   mass, centre of mass and inertia.
// - Named points: points fixed to a link, declared in configuration (robot.yaml), carried here
//   so FK computes them in the same pass.
// - The order of q is `options.joint_order` (e.g. the robot's SDK motor order), independent of
//   the body order; `Body::q_index` maps between them.
//
// Supported joint types: revolute, continuous (no position limits) and fixed. Prismatic,
// planar, floating and mimic joints are rejected with an Error naming the joint.
//
// Thread safety: a RobotModel is immutable after construction; share it freely by const
// reference.
#pragma once

#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <vector>

#include "retarget/pose.h"

namespace ikeer::retarget {

// A point fixed to a URDF link, given in that link's frame L.
struct NamedPoint {
  std::string name;
  std::string link;
  Eigen::Vector3d p_LP = Eigen::Vector3d::Zero();
};

struct RobotModelOptions {
  // The movable joints in the order of the q vector. Empty: every movable joint, in the body
  // (topological) order. When given, it must name every movable joint exactly once.
  std::vector<std::string> joint_order;
  // The floating-base link. Empty: the URDF's root link. When given, it must be that root.
  std::string root_link;
  // Points to carry (see NamedPoint); names must be unique.
  std::vector<NamedPoint> points;
};

class RobotModel {
 public:
  // One rigid body: a movable link plus every link fixed to it.
  struct Body {
    std::string link;   // URDF link at the body's origin
    std::string joint;  // URDF joint that moves it; empty for the root
    int parent = -1;    // parent body; -1 for the root
    int q_index = -1;   // entry of q driving `joint`; -1 for the root
    // Joint frame J in the parent body frame P. B coincides with J at q = 0 and rotates about
    // axis_J, so p_PB = X_PJ.p for every q.
    Pose<double> X_PJ;
    Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();  // unit; the same vector in J and in B
    // Rodrigues' formula premultiplied by R_PJ, so FK needs no axis algebra per call:
    //   R_PB(q) = R_PJ (I + sin q [a]x + (1 - cos q) [a]x^2) = A + sin q B + (1 - cos q) C.
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    // Inertial of the body (its link plus fixed children). Zero mass is allowed.
    double mass = 0.0;
    Eigen::Vector3d p_BBcm = Eigen::Vector3d::Zero();    // centre of mass, in B
    Eigen::Matrix3d I_BBcm_B = Eigen::Matrix3d::Zero();  // inertia about Bcm, expressed in B
  };

  // Every URDF link, as a frame F rigidly attached to a body.
  struct Frame {
    std::string name;  // URDF link name
    int body = 0;
    Pose<double> X_BF;  // identity for a body's own link
  };

  // A named point P rigidly attached to a body.
  struct Point {
    std::string name;
    std::string link;  // the link it was declared on
    int body = 0;
    Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();
  };

  // A movable joint, indexed by its entry in q.
  struct Joint {
    std::string name;
    int body = 0;        // the body it moves
    double lower = 0.0;  // position limits (rad); -inf / +inf for continuous joints
    double upper = 0.0;
    double velocity = 0.0;  // |qdot| limit (rad/s); +inf when the URDF gives none
    double effort = 0.0;    // |torque| limit (N m); +inf when the URDF gives none
  };

  // Loads and validates a URDF. Every Error names `path` (or `source_name`) and the element.
  static RobotModel FromUrdfFile(const std::string& path, const RobotModelOptions& options = {});
  static RobotModel FromUrdfString(const std::string& urdf_xml, const std::string& source_name,
                                   const RobotModelOptions& options = {});

  RobotModel() = default;  // empty; use the factories

  const std::string& name() const { return name_; }      // <robot name=...>
  const std::string& source() const { return source_; }  // URDF path, for messages
  const std::string& root_link() const { return bodies_.front().link; }

  int num_q() const { return static_cast<int>(joints_.size()); }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  int num_frames() const { return static_cast<int>(frames_.size()); }
  int num_points() const { return static_cast<int>(points_.size()); }

  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Frame>& frames() const { return frames_; }
  const std::vector<Point>& points() const { return points_; }
  const std::vector<Joint>& joints() const { return joints_; }  // in q order
  const Body& body(int i) const { return bodies_[i]; }
  const Frame& frame(int i) const { return frames_[i]; }
  const Point& point(int i) const { return points_[i]; }
  const Joint& joint(int i) const { return joints_[i]; }

  // Name lookups (set-up time, not for hot loops). They throw Error naming the missing name
  // and the robot's URDF; the Has* forms only answer.
  int JointIndex(const std::string& joint_name) const;  // entry in q
  int FrameIndex(const std::string& link_name) const;
  int PointIndex(const std::string& point_name) const;
  bool HasJoint(const std::string& joint_name) const { return joint_ids_.count(joint_name) > 0; }
  bool HasFrame(const std::string& link_name) const { return frame_ids_.count(link_name) > 0; }
  bool HasPoint(const std::string& point_name) const { return point_ids_.count(point_name) > 0; }

  std::vector<std::string> joint_names() const;  // in q order
  Eigen::VectorXd lower_limits() const;          // in q order
  Eigen::VectorXd upper_limits() const;
  Eigen::VectorXd velocity_limits() const;
  Eigen::VectorXd effort_limits() const;
  double total_mass() const { return total_mass_; }

 private:
  std::string name_;
  std::string source_;
  std::vector<Body> bodies_;
  std::vector<Frame> frames_;
  std::vector<Point> points_;
  std::vector<Joint> joints_;
  std::unordered_map<std::string, int> joint_ids_;
  std::unordered_map<std::string, int> frame_ids_;
  std::unordered_map<std::string, int> point_ids_;
  double total_mass_ = 0.0;

  friend class RobotModelBuilder;
};

}  // namespace ikeer::retarget
