// Per-frame contact weights of the feet: the binary human contacts (ground_contact.h) ramped,
// so that what depends on them — the grounded foot targets (retarget_targets.h), the
// `foot_contact` and `skating` losses — fades in and out over a few frames around each contact
// change instead of switching. A switch moves the optimum by the foot's hover or slide in one
// frame, and the refinement follows it with a step of the pelvis (8–10 mm at a flip on real
// co-speech motion, 74 flips in 64 s).
//
// The ramp lies inside the contact: with d(t) the distance in frames from t to the nearest
// frame on which the foot is not in contact (the sequence's ends do not count as one),
//
//   w(t, side) = c(t, side) · min(1, d(t) / (r + 1)),   r = round(ramp_s · fps / 2)
//
// (ramp_s = 0: r = 0, the binary contacts). Properties: w ∈ [0, 1]; |w(t + 1) − w(t)| <=
// 1 / (r + 1); w = 0 on every frame the foot is off the floor and 1 deeper than r frames
// inside a contact. The ramp used to be centred on the change (a moving average), which kept
// a lifting foot's target pressed towards the floor for r frames after the human foot had
// left it: on real mocap those frames were robot feet sliding on the floor at ~1 m/s, a third
// of the measured skating.
#pragma once

#include <Eigen/Core>

namespace ikeer::retarget {

// r of the ramp for `ramp_s` seconds at `fps`. Throws Error for a negative ramp or fps <= 0.
int ContactRampHalfWidth(double ramp_s, double fps);

// w (T, C) from contacts (T, C) with half width r >= 0 (above). Throws Error for r < 0.
Eigen::MatrixXd RampContactWeights(const Eigen::MatrixXd& contacts, int half_width);

}  // namespace ikeer::retarget
