// Stage `retarget_metrics`: the retargeting quality of a sequence, as metrics.md defines it, in
// its report (and in every sample's metadata). It measures; it never drops.
//
// All robot quantities come from FK of the final `seq.robot`; the world frame W has the ground at
// z = 0 (ik_init places the soles there). Keypoint set and conventions, as reported:
//   g_mpjpe_m           mean ‖p_robot − p_target‖ over frames and the 12 PHUMA keypoints
//                       (hips, knees, ankles, shoulders, elbows, wrists of the keypoint map),
//                       against the *scaled* human targets (m)
//   joint_violation_*   beyond the URDF limits: max and mean amount (rad), fraction of frames
//   foot_contact_m      mean |z| of the robot toe and heel points on frames where the human foot
//                       is in contact (m); NaN when the human never touches the ground
//   skating_mps         mean horizontal speed of toe/heel points while they are within 2.5 mm of
//                       the ground (m/s); NaN when the robot feet never touch — never 0
//   jerk_mps3           mean ‖Δ³p‖·fps³ of wrists (wrist_yaw links) and feet (ankle_roll links)
//   ncc_robot, ncc_human  NCC(E_m, E_a): E_m of the upper-body keypoints (torso, shoulders,
//                       elbows, wrists) against the audio energy envelope
//   align_human         BEAT2 BC ("paper" mode, the code of record) of the human source, over
//                       the 13 upper-body joints U
//   align_robot         BC of the 7 robot links with a human counterpart in U (torso_link ←
//                       spine3, shoulder_yaw ← shoulders, elbow ← elbows, wrist_yaw ← wrists),
//                       pelvis-relative, each normalised by the BEAT2 mean speed of its human
//                       joint times that limb's scale (a per-sequence stand-in for the corpus
//                       mean `ikeer eval` uses)
//   align_human_links   the human's BC over the same 7 joints: the like-for-like reference
//   penetration_ground_*, penetration_self_*, sliding_frac, contact_preservation,
//   zmp_margin_max_m    OmniRetarget / holosoma feasibility figures and the worst ZMP margin
//                       (filters/feasibility_metrics.h has their definitions)
//   l1_diversity_robot, l1_diversity_human  L1 diversity S / T of this sequence (metrics.md;
//                       corpus value Σ S / Σ T) over the pelvis-relative positions of those 7
//                       links / joints (m)
#pragma once

#include "curation/core/stage.h"

namespace ikeer::retarget {

curation::StageInfo RetargetMetricsStageInfo();

}  // namespace ikeer::retarget
