// A retargeted robot motion: floating-base pose and joint angles per frame, in the robot's
// world frame W (Z-up, X forward, Y left; metres, radians).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace ikeer::retarget {

struct RobotTrajectory {
  double fps = 30.0;
  Eigen::MatrixXd p_WR;                  // (T, 3) root (pelvis) position in W
  std::vector<Eigen::Quaterniond> R_WR;  // T root orientations (Eigen quaternions, unit)
  Eigen::MatrixXd q;         // (T, 29) joint angles in the robot's configured (SDK) order
  Eigen::MatrixXd contacts;  // (T, 2) 1 = foot in contact (left, right); may be empty

  int frames() const { return static_cast<int>(q.rows()); }
  bool empty() const { return q.rows() == 0; }
};

}  // namespace ikeer::retarget
