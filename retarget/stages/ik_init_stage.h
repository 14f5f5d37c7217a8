// Stage `ik_init`: the IK-EER method's sparse-keypoint IK initialisation. Per sequence it
// detects the human's foot contacts and ground (ground_contact.h), scales the subject onto the
// robot (human_scaling.h), builds per-frame keypoint targets (retarget_targets.h) and solves
// every frame with the per-frame Ceres IK (ik_solver.h), warm-started from the previous frame.
// It fills `seq.robot` (fps, p_WR, R_WR, q, contacts) for the refinement stage.
//
// Root orientation is inherited from the human (pelvis R_WJ · R_JR); the root position and the
// 29 joints (bounded by the URDF limits) are solved for. The keypoint map is read from
// `keypoint_map` relative to the job's config folder; when that parameter is left at its
// default and the file is not there, the map shipped beside the robot's configs is used
// (<configs>/robots/<robot>/robot.yaml -> <configs>/keypoint_maps/g1_smplx.yaml).
//
// Metrics (all deterministic; wall time is the engine's per-stage `seconds`):
//   pos_err_mean_m / pos_err_max_m  over frames and keypoints with an ik_init position weight
//   rot_err_mean_rad / rot_err_max_rad  likewise for rotation weights (geodesic angle)
//   iterations_mean / iterations_max, unusable_frames (Ceres gave no usable step)
//   ground_z_m (human foot-joint floor, W), ground_shift_m, ground_from_contacts
//   contact_frac_left / contact_frac_right, scale_root, scale_<chain>
#pragma once

#include "curation/core/stage.h"

namespace ikeer::retarget {

curation::StageInfo IkInitStageInfo();

}  // namespace ikeer::retarget
