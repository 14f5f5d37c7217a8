// AMASS motion files (`.npz`, SMPL-X or SMPL+H fits) as the same io::SmplxMotion the BEAT2
// reader fills, and the change of up axis from AMASS's Z-up world to SMPL-X's Y-up.
//
// Members read (nothing else in the file is decoded, so AMASS's object arrays and whatever else
// a release adds never matter):
//   poses   (T, 165) SMPL-X: 55 joints in SMPL-X order (root, body 21, jaw, eyes 2, hands 30)
//           (T, 156) SMPL+H: 52 joints (root, body 21, hands 30; no jaw or eyes), widened to
//                    55 with jaw and eyes at zero (the hand joints have SMPL-X's order)
//   trans   (T, 3)
//   betas   (N,) with N in 1..400 (AMASS: 10 or 16; SMPL-X 2020: 300); optional, or (T, N)
//           per frame (the first row is taken)
//   gender  a str ('<U') or bytes ('|S') scalar: male, female or neutral; optional
//   rate    `mocap_frame_rate` (SMPL-X releases) or `mocap_framerate` (SMPL+H releases), int or
//           float (AMASS writes e.g. 120.0000458 or 59.99); one of them is required, and both
//           must agree when both are present
// Any dtype numpy writes for these (f2/f4/f8, either byte order, C or Fortran order) is fine.
//
// The up-axis rule. AMASS keeps the mocap world: Z is up, and `poses[0:3]` (root_orient)
// includes the +90 deg turn about X that stands the Y-up SMPL body upright in it. BEAT2 keeps
// SMPL-X's own Y-up world. The loaded motion says which in `up_axis` (kZ for AMASS); the rest
// of the pipeline (retarget/human_fk, frame_conversion.h) expects Y-up, so convert with
// AmassZUpToYUp before FK. The conversion is the proper rotation R_YZ = Rx(-90 deg),
//     (x, y, z)_Z-up  ->  (x, z, -y)_Y-up,     det R_YZ = +1 (never the y/z swap, a mirror).
// After it, SMPL-X's Y-up -> robot Z-up (R_WS of frame_conversion.h) composes to
// R_WS R_YZ = Rz(+90 deg): AMASS's world and the robot's share their up axis and differ by a
// yaw only.
//
// Thread safety: free functions without shared state.
#pragma once

#include <Eigen/Core>
#include <string>

#include "io/npz.h"
#include "io/smplx_motion.h"

namespace ikeer::io {

// Reads an AMASS .npz (see above). Error naming the file and member when a needed member is
// missing, pickled, of the wrong kind or shape; MotionShapeError (beat2_corpus.h) when the
// arrays disagree with each other (frame counts) or the rate is not a rate. The result has
// up_axis = kZ and source_skeleton kSmplx or kSmplh; model is "smplx" or "smplh".
SmplxMotion LoadAmassMotion(const NpzArchive& npz);
SmplxMotion LoadAmassMotion(const std::string& npz_path);

// R_YZ = Rx(-90 deg): maps Z-up world coordinates to Y-up ones.
Eigen::Matrix3d ZUpToYUpRotation();

// `motion` re-expressed in the Y-up world (a copy when it is already Y-up). Only the root
// changes, because SMPL rotates the body about the rest pelvis J_0 and then adds `trans`:
//     p = R_0 (x - J_0) + J_0 + trans.
// Rotating the world by R_YZ gives R_0' = R_YZ R_0 and trans' = R_YZ (J_0 + trans) - J_0.
// `J_pelvis` is J_0 of the rest skeleton the FK will use (e.g. SmplxSkeleton::Neutral()'s
// pelvis, or the subject's from the body model): with any other J_0 the pelvis would land
// (R_YZ - I)(J_0 - J_pelvis) off.
SmplxMotion AmassZUpToYUp(const SmplxMotion& motion, const Eigen::Vector3d& J_pelvis);

}  // namespace ikeer::io
