// Point tracks of a finished trajectory read from its FK (retarget/trajectory_fk.h), and the
// figures computed on them that both the robot_attributes filter (which thresholds them) and
// retarget_metrics (which reports them) need: one function each, so the filter judges exactly
// the number the report shows.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::retarget {

// The world positions of the model's named points `points` over the trajectory: (T, 3P), point
// i in columns 3i..3i+2 (e.g. the feet's toe and heel, for skating and contact).
Eigen::MatrixXd NamedPointTracks(const TrajectoryFk& fk, const std::vector<int>& points);

// G_MPJPE (motion_metrics.h) of the keypoint-map keypoints `keypoints` against the targets the
// trajectory was solved for (frame-major points). Throws Error as GlobalMpjpe does (no
// keypoints, frame counts that differ, a non-finite value).
double TrajectoryGlobalMpjpe(const TrajectoryFk& fk, const KeypointMap& map,
                             const std::vector<int>& keypoints, const RetargetTargets& targets);

}  // namespace ikeer::retarget
