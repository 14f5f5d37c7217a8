#include "retarget/segment_calibration.h"

#include <Eigen/Geometry>

#include "retarget/frame_conversion.h"

namespace ikeer::retarget {

std::vector<Eigen::Matrix3d> ComputeSegmentCalibration(const KeypointMap& map,
                                                       const SmplxSkeleton& skeleton) {
  std::vector<Eigen::Matrix3d> R_cal(static_cast<size_t>(map.num_keypoints()),
                                     Eigen::Matrix3d::Identity());
  for (int k = 0; k < map.num_keypoints(); ++k) {
    const Keypoint& kp = map.keypoint(k);
    if (kp.offset != Keypoint::Offset::kScaled) continue;
    const Keypoint& parent = map.keypoint(kp.parent);
    const Eigen::Vector3d v_human = SmplxToRobotPosition(
        skeleton.rest_position(kp.human_joint) - skeleton.rest_position(parent.human_joint));
    const Eigen::Vector3d v_robot = kp.p_WP_calib - parent.p_WP_calib;
    // A degenerate segment has no direction to calibrate; it keeps the human's (identity).
    if (v_human.norm() < 1e-9 || v_robot.norm() < 1e-9) continue;
    R_cal[static_cast<size_t>(k)] =
        Eigen::Quaterniond::FromTwoVectors(v_human, v_robot).normalized().toRotationMatrix();
  }
  return R_cal;
}

}  // namespace ikeer::retarget
