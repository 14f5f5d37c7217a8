// Stage `ik_init`: the IK-EER method's sparse-keypoint IK initialisation. Per sequence it
// solves every frame of the retarget targets (seq.retarget, made by `retarget_targets` from the
// job's `retarget:` section) with the per-frame Ceres IK (ik_solver.h), warm-started from the
// previous frame, and fills `seq.robot` (fps, p_WR, R_WR, q, contacts) for the refinement.
//
// Root orientation is inherited from the human (pelvis R_WJ · R_JR); the root position and the
// joints (bounded by the URDF limits) are solved for.
//
// Metrics (all deterministic; wall time is the engine's per-stage `seconds`):
//   pos_err_mean_m / pos_err_max_m  over frames and keypoints with an ik_init position weight
//   rot_err_mean_rad / rot_err_max_rad  likewise for rotation weights (geodesic angle)
//   iterations_mean / iterations_max, unusable_frames (Ceres gave no usable step)
#pragma once

#include "curation/core/stage.h"

namespace ikeer::retarget {

curation::StageInfo IkInitStageInfo();

}  // namespace ikeer::retarget
