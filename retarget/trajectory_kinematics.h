// Forward kinematics of one frame of a robot trajectory: the step every consumer of a finished
// trajectory (filters, metrics, exports, the viewer) takes per frame. One function, so the
// root-orientation normalisation and the argument order are written once.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "retarget/robot_kinematics.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::retarget {

// FK of frame t of `traj` (root p_WR, R_WR from the normalised quaternion, joints q) into *data.
inline void TrajectoryFrameKinematics(const RobotModel& model, const RobotTrajectory& traj, int t,
                                      RobotData<double>* data) {
  const Eigen::Matrix3d R_WR = traj.R_WR[static_cast<size_t>(t)].normalized().toRotationMatrix();
  const Eigen::Vector3d p_WR = traj.p_WR.row(t).transpose();
  const Eigen::VectorXd q = traj.q.row(t).transpose();
  ForwardKinematics(model, p_WR, R_WR, q, data);
}

}  // namespace ikeer::retarget
