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
  // Frames [begin, end) of every member that has rows (an empty member stays empty); the
  // caller checks that the range is inside each.
  RobotTrajectory Slice(int begin, int end) const {
    const int n = end - begin;
    RobotTrajectory out;
    out.fps = fps;
    if (q.rows() > 0) out.q = q.middleRows(begin, n);
    if (p_WR.rows() > 0) out.p_WR = p_WR.middleRows(begin, n);
    if (!R_WR.empty()) out.R_WR.assign(R_WR.begin() + begin, R_WR.begin() + end);
    if (contacts.rows() > 0) out.contacts = contacts.middleRows(begin, n);
    return out;
  }
};

}  // namespace ikeer::retarget
