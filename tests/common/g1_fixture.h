// The project's G1 description (configs/robots/unitree_g1_29dof) and its SMPL-X keypoint map,
// loaded once per test process and shared by the tests that need the real robot.
#pragma once

#include <Eigen/Core>
#include <algorithm>

#include "common/test_util.h"
#include "retarget/keypoint_map.h"
#include "retarget/pose.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::testing {

inline const retarget::RobotDescription& G1() {
  static const retarget::RobotDescription* g1 = new retarget::RobotDescription(
      retarget::LoadRobotDescription(SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml"));
  return *g1;
}

inline const retarget::KeypointMap& G1Map() {
  static const retarget::KeypointMap* map = new retarget::KeypointMap(
      retarget::KeypointMap::Load(SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", G1()));
  return *map;
}

// A robot standing upright with its left foot flat, sole on the floor z = 0, both ankles
// pitched by `lean` (rad; < 0 tips the body forward over the toes), shifted by offset_W.
struct Standing {
  Eigen::Vector3d p_WR;
  Eigen::Matrix3d R_WR;
  Eigen::VectorXd q;
};
inline Standing StandingPose(const retarget::RobotDescription& robot, double lean,
                             const Eigen::Vector3d& offset_W = Eigen::Vector3d::Zero()) {
  const retarget::RobotModel& model = robot.model;
  retarget::RobotData<double> data(model);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.num_q());
  retarget::ForwardKinematics(model, Eigen::Vector3d::Zero().eval(),
                              Eigen::Matrix3d::Identity().eval(), zero, &data);
  double sole = 0;
  for (int p : robot.foot("left").contact_points) sole = std::min(sole, data.p_WP[p].z());
  const int foot = robot.foot("left").frame;
  retarget::Pose<double> X_WF = retarget::FramePose(model, data, foot);
  X_WF.p.z() -= sole;  // the upright foot, sole on the floor
  Eigen::VectorXd q = zero;
  q(model.JointIndex("left_ankle_pitch_joint")) = lean;
  q(model.JointIndex("right_ankle_pitch_joint")) = lean;
  retarget::ForwardKinematics(model, Eigen::Vector3d::Zero().eval(),
                              Eigen::Matrix3d::Identity().eval(), q, &data);
  const retarget::Pose<double> X_WR = X_WF * retarget::FramePose(model, data, foot).inverse();
  return {X_WR.p + offset_W, X_WR.R, q};
}

}  // namespace ikeer::testing
