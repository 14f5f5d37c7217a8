// Per-frame contact weights of the feet: the binary human contacts (ground_contact.h) ramped,
// so that what depends on them — the grounded foot targets (retarget_targets.h), the
// `foot_contact` and `skating` losses — fades in and out over a few frames around each contact
// change instead of switching. A switch moves the optimum by the foot's hover or slide in one
// frame, and the refinement follows it with a step of the pelvis (8–10 mm at a flip on real
// co-speech motion, 74 flips in 64 s).
//
//   w(t, side) = (1 / (2r + 1)) Σ_{d = −r..r} c(clamp(t + d, 0, T − 1), side)
//
// a centred moving average of the 0/1 contacts over 2r + 1 frames, r = round(ramp_s · fps / 2)
// (ramp_s = 0: r = 0, the binary contacts). Properties: w ∈ [0, 1]; |w(t + 1) − w(t)| <=
// 1 / (2r + 1); w = 1 where the foot is planted on all of t − r .. t + r and 0 where it is off
// on all of them, so long contacts keep their full weight and long swings none.
#pragma once

#include <Eigen/Core>

namespace ikeer::retarget {

// r of the ramp for `ramp_s` seconds at `fps`. Throws Error for a negative ramp or fps <= 0.
int ContactRampHalfWidth(double ramp_s, double fps);

// w (T, C) from contacts (T, C) with half width r >= 0 (above). Throws Error for r < 0.
Eigen::MatrixXd RampContactWeights(const Eigen::MatrixXd& contacts, int half_width);

}  // namespace ikeer::retarget
