// Stage `robot_attributes`: the IK-EER method's robot-attribute filtering (method.md step 4).
// Drops retargeted sequences the robot cannot execute, or that do not follow the human well
// enough to be worth keeping.
//
// Runs after ik_init or ikeer_refine (default needs: ik_init); reads seq.robot (the trajectory),
// its FK (the sequence's cache, Sequence::RobotFk: one pass shared with retarget_metrics) and
// seq.retarget (the targets the trajectory was solved for). Each check is a unit of its own with
// its parameters (filters/robot_checks/); every check is measured on every sequence, then they
// are taken in this fixed order and the first that fails drops the sequence, with its reason
// code:
//
//   joint_limits     worst joint position beyond the URDF limits > joint_limit_tolerance_rad.
//                    Bad frames: those with any joint beyond by more than the tolerance.
//   joint_velocity   |q[t] − q[t−1]|·fps > velocity_limit_scale × the URDF velocity limit on
//                    more than max_velocity_frame_fraction of the frames (default 0: any frame,
//                    as ProtoMotions rejects any DoF over its speed cap). Bad frames: each frame
//                    t whose step from t − 1 is over.
//   self_collision   capsule penetration depth (retarget/collision_model.h, the robot's
//                    `collision` file) > self_collision_depth_m on more than
//                    self_collision_max_frames frames. Bad frames: those frames.
//   unreachable      fraction of frames on which a scaled human wrist target (reach_keypoints of
//                    the keypoint map), expressed in the robot's root frame R (the trajectory's
//                    p_WR, R_WR), falls outside that keypoint's reachability map
//                    (filters/reachability_map.h, cached under JobResources::cache_dir) >
//                    max_unreachable_fraction. Bad frames: those frames.
//   pose_error       G_MPJPE (retarget/metrics/motion_metrics.h, PHUMA's 12 keypoints against
//                    the scaled targets) > max_g_mpjpe_m. Whole sequence.
//   skating          skating velocity of the robot's toe and heel points (motion_metrics.h,
//                    PHUMA's definition with skating_height_m) > max_skating_mps. NaN (the feet
//                    never touch the floor) is not a failure. Whole sequence.
//   balance          on the frames where a robot foot is in contact (the retargeting's contact
//                    labels, or its lowest sole contact point below contact_height_m), the ZMP
//                    (balance_model static: the ground projection of the whole-body CoM)
//                    lies more than balance_margin_m outside the support polygon (convex hull
//                    of the contact points of the feet in contact, filters/balance.h) for at
//                    least balance_min_s in a row (KungfuBot's rule, with the support polygon
//                    standing in for the CoP). Frames with no foot in contact are not judged
//                    and break a run. Bad frames: the runs that long.
//
// The floor is z = 0 (the retargeting stages put it there). Metrics (on Keep and Drop alike):
//   joint_violation_max_rad, joint_violation_frames (fraction), joint_velocity_max_ratio
//   (largest |qdot| / limit), joint_velocity_max_radps, joint_velocity_over_frac,
//   self_collision_depth_max_m (> 0 overlap, < 0 the closest gap), self_collision_frames,
//   unreachable_frac and unreachable_frac_<keypoint>, g_mpjpe_m, skating_mps,
//   balance_support_frac (frames with a foot in contact), com_outside_max_m (largest signed
//   distance of the CoM projection to the support polygon; NaN when never in contact),
//   balance_outside_max_s (longest run beyond the margin).
// Details name the joint, the links, the keypoint or the frame at fault.
//
// Each stage instance loads the collision model and obtains the reachability maps once, at
// construction (ReachabilityMaps::LoadOrBuild shares one build between threads).
#pragma once

#include "curation/core/stage.h"

namespace ikeer::filters {

curation::StageInfo RobotAttributesStageInfo();

}  // namespace ikeer::filters
