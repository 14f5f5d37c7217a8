// The forward kinematics of every frame of a finished robot trajectory, computed once and read
// by everything that measures or judges it: robot_attributes' checks, retarget_metrics, the
// feasibility and balance figures. It is a cache of `seq.robot` (curation/core/sequence.h,
// Sequence::RobotFk): it remembers the trajectory it was computed from and is recomputed when
// that trajectory (or the model) is no longer the one asked about, so a stage that changes the
// trajectory can never be judged on the FK of the old one.
//
//   const TrajectoryFk& fk = seq.RobotFk(robot.model);
//   const Pose<double>& X_WB = fk.frame(t).X_WB[b];          // body b at frame t
//   const Eigen::Vector3d p_WK = fk.Point(t, kp.body, kp.p_BP);  // a keypoint
//   const Eigen::Vector3d p_WCm = fk.p_WCm(t);              // centre of mass
//
// Each frame is exactly TrajectoryFrameKinematics (trajectory_kinematics.h): the root quaternion
// normalised, then ForwardKinematics, so a figure read from here equals the one a per-frame
// FK loop gave before.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/pose.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::retarget {

class TrajectoryFk {
 public:
  // FK of every frame of `traj` on `model` (which must outlive this object). Throws Error when
  // traj's p_WR / R_WR / q do not have one row per frame or q is not the model's width.
  TrajectoryFk(const RobotModel& model, const RobotTrajectory& traj);

  int frames() const { return static_cast<int>(frames_.size()); }
  const RobotModel& model() const { return *model_; }
  // Body poses and named points of frame t.
  const RobotData<double>& frame(int t) const { return frames_[static_cast<size_t>(t)]; }
  // The world position of point p_BP fixed in body b, at frame t.
  Eigen::Vector3d Point(int t, int body, const Eigen::Vector3d& p_BP) const {
    return TransformPoint(frame(t).X_WB[static_cast<size_t>(body)], p_BP);
  }
  // The whole-body centre of mass at frame t (CenterOfMass of the frame).
  Eigen::Vector3d p_WCm(int t) const { return p_WCm_.row(t).transpose(); }

  // Whether this is the FK of `traj` on `model`: the same model object and exactly the same
  // root positions, orientations and joint values (contacts and fps do not enter the FK).
  bool Matches(const RobotModel& model, const RobotTrajectory& traj) const;

  // Frames [begin, end) as an FK of their own (the cache of a trimmed piece). Throws Error for
  // a range outside [0, frames()].
  TrajectoryFk Slice(int begin, int end) const;

 private:
  TrajectoryFk() = default;

  const RobotModel* model_ = nullptr;
  // What the FK was computed from, for Matches().
  Eigen::MatrixXd p_WR_, q_;
  std::vector<Eigen::Quaterniond> R_WR_;
  std::vector<RobotData<double>> frames_;
  Eigen::MatrixXd p_WCm_;  // (T, 3)
};

}  // namespace ikeer::retarget
