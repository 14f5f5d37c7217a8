// The human root joint's orientation, low-passed before the robot inherits it.
//
// The refinement does not solve for the robot's root orientation: it takes the human pelvis's
// (retarget_targets.h). On raw optical mocap that orientation carries marker jitter (a few
// tenths of a degree per frame on the CMU clips of ../shared); with the feet held on the
// floor, every such wobble of the pelvis must be undone by moving the root position, so the
// robot's root shook more than the source (median root jerk 290 m/s³ against the source's
// 85–145), and its wrists with it, and no smoothness weight could remove it: the jitter was in
// the targets. A centred, triangular-weighted average of the sign-aligned unit quaternions
//
//   q̄(t) = normalise(Σ_{|d| <= h} (1 − |d| / (h + 1)) · q(clamp(t + d))),   h = round(s · fps / 2)
//
// removes it (s = 0: unchanged). Accurate for the small spreads inside a window of a few
// frames; frames at the ends average the frames that exist.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/human_fk.h"

namespace ikeer::retarget {

// h for a window of `seconds` at `fps`. Throws Error for negative seconds or fps <= 0.
int RootSmoothingHalfWidth(double seconds, double fps);

// R_WJ(t) of `joint`, smoothed with half width h >= 0 (above), one per frame.
std::vector<Eigen::Matrix3d> SmoothRootOrientation(const HumanKeypoints& human, int joint,
                                                   int half_width);

}  // namespace ikeer::retarget
