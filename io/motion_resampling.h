// Resampling a motion to another frame rate: slerp for rotations, linear interpolation for
// translations, on the output frame times k / fps_out.
//
// The time grid. Source frame i is at i / fps_in; output frame k at k / fps_out, for every k
// whose time lies within the source's span [0, (T_in - 1) / fps_in], so nothing is
// extrapolated: T_out = floor((T_in - 1) · fps_out / fps_in + 1e-9) + 1 (a T_in = 1 motion
// stays one frame). 120 -> 30 fps keeps source frames 0, 4, 8, ...; 30 -> 120 puts three
// interpolated frames between each pair. Frame k's time, and hence its audio alignment, is
// k / fps_out as everywhere else.
//
// Rotations are interpolated as unit quaternions along the shorter arc (Eigen's slerp), so an
// axis-angle sign flip between frames (θ and 2π - θ about opposite axes) is harmless. No
// low-pass filter is applied when decimating: motion capture at 60-120 Hz has next to no
// content above 15 Hz, and slerp/lerp between kept samples is what GMR and PHC do too.
//
// Thread safety: free functions without shared state.
#pragma once

#include "io/joint_motion.h"
#include "io/smplx_motion.h"

namespace ikeer::io {

// One output frame: source frames i0 and i0 + 1 blended with weight alpha in [0, 1).
struct ResampleStep {
  int i0 = 0;
  double alpha = 0.0;
};

// The grid described above. Error for non-positive or non-finite rates; an empty motion gives
// an empty grid.
std::vector<ResampleStep> ResampleGrid(int frames_in, double fps_in, double fps_out);

// SMPL-X layout: each joint's local axis-angle rotation slerped, `trans` linear; betas, model,
// gender, skeleton and up axis kept. A copy when the rates already agree.
SmplxMotion ResampleMotion(const SmplxMotion& motion, double fps_out);

// Global joint frames: each joint's R_WJ slerped and p_WJ linear (a bone turning fast is
// shortened between samples by O(step²), as any chord is). A copy when the rates agree.
JointMotion ResampleMotion(const JointMotion& motion, double fps_out);

}  // namespace ikeer::io
