// The point sets the retargeting metrics are defined over (metrics.md), in one place so that
// retarget_metrics' per-sequence numbers, robot_attributes' thresholds and `ikeer eval`'s table
// measure the same points.
#pragma once

#include <array>

namespace ikeer::retarget {

// PHUMA's 12 G_MPJPE keypoints, by keypoint-map name (configs/keypoint_maps/g1_smplx.yaml).
inline constexpr std::array<const char*, 12> kPhumaMpjpeKeypoints = {
    "left_hip",      "right_hip",      "left_knee",  "right_knee",  "left_ankle", "right_ankle",
    "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist"};

// The G1 links standing for the upper-body joints U of the Align metric: the SMPL-X joint whose
// motion they follow (and whose BEAT2 mean speed normalises them in the streaming metric) and
// the keypoint-map chain whose scale applies ("" = the root's).
struct UpperBodyLink {
  const char* link;
  int human_joint;
  const char* chain;
};
inline constexpr std::array<UpperBodyLink, 7> kUpperBodyLinks = {{
    {"torso_link", 9, ""},
    {"left_shoulder_yaw_link", 16, "left_arm"},
    {"right_shoulder_yaw_link", 17, "right_arm"},
    {"left_elbow_link", 18, "left_arm"},
    {"right_elbow_link", 19, "right_arm"},
    {"left_wrist_yaw_link", 20, "left_arm"},
    {"right_wrist_yaw_link", 21, "right_arm"},
}};

}  // namespace ikeer::retarget
