// One BEAT2 sequence's body motion as loaded from `smplxflame_30/<id>.npz`, in SMPL-X's own
// frame (Y-up, +Z forward, +X the subject's left) and units (radians, metres).
#pragma once

#include <Eigen/Core>
#include <string>

namespace ikeer::io {

struct SmplxMotion {
  // Frame rate (BEAT2: `mocap_frame_rate` = 30).
  double fps = 30.0;
  // (T, 165): 55 joints × axis-angle, SMPL-X joint order; [0:3] is global_orient.
  Eigen::MatrixXd poses;
  // (T, 3): root translation (m), applied after global_orient about the rest pelvis joint.
  Eigen::MatrixXd trans;
  // (300,) SMPL-X 2020 shape coefficients (may be shorter in other corpora).
  Eigen::VectorXd betas;
  std::string model = "smplx2020";
  std::string gender = "neutral";

  int frames() const { return static_cast<int>(poses.rows()); }
  double duration_s() const { return frames() / fps; }
};

}  // namespace ikeer::io
