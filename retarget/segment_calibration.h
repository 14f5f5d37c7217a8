// The per-subject calibration of the scaled keypoint segments: for every keypoint with
// `chain: <c>`, the rotation R_cal that turns the subject's rest segment (parent joint -> joint,
// from the rest skeleton the human FK ran on) onto the robot's segment at the keypoint map's
// calibration pose. The targets apply it in the parent joint's frame (retarget_targets.h), so
// the subject's rest pose maps exactly onto the robot's calibration pose whatever the
// subject's proportions.
//
// Why: the targets hang the scaled human limbs from the robot's own rigid hips and shoulders.
// The neutral SMPL-X rest skeleton is asymmetric: its left hip sits 1.1 cm higher (a 5 deg tilt
// of the hip line) and its left leg is 1.25 cm longer and splays differently, which together
// keep both of its feet on the floor. The G1's hip and shoulder lines are level and its legs
// equal; copying the human leg directions onto the robot's level hips makes the two ankle
// targets disagree in height on a level stance, and the robot's rigid pelvis rolls to reach
// them. With R_cal the human's rest hip line maps onto the robot's level one (and the shoulder
// line likewise) and each limb segment onto the robot's, so the stance the human holds at rest
// is the robot's calibration stance, both feet at one height.
//
// R_cal also makes the position targets agree with the rotation targets: a link's rotation
// target is R_WJ(t) · R_WF(calib), under which the robot's segment points along
// R_WJ(t) · v_robot; the calibrated position target points the same way.
//
//   R_cal(k) = the smallest rotation with R_cal · v_human(k) ∥ v_robot(k), where
//     v_human(k) = R_WS (J_k − J_parent(k))             (rest skeleton, robot axes; R_WJ = I)
//     v_robot(k) = p_WP_calib(k) − p_WP_calib(parent(k))   (robot FK at calibration, R_WR = I)
//   identity for the root and rigid keypoints, and for a zero-length segment on either side.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/keypoint_map.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {

// One rotation per keypoint of `map`, in keypoint order (see above).
std::vector<Eigen::Matrix3d> ComputeSegmentCalibration(const KeypointMap& map,
                                                       const SmplxSkeleton& skeleton);

}  // namespace ikeer::retarget
