// One sequence's SMPL-X-layout body motion: BEAT2's `smplxflame_30/<id>.npz` (SMPL-X's own
// frame: Y-up, +Z forward, +X the subject's left; radians, metres), or an AMASS file
// (io/amass_motion.h: SMPL-X or SMPL+H widened to 55 joints, Z-up until converted).
#pragma once

#include <Eigen/Core>
#include <string>

namespace ikeer::io {

// The body model a motion was fitted with. SMPL+H has the SMPL-X body and hands but no jaw or
// eyes; its poses are stored widened to the 55 SMPL-X joints with those three at zero.
enum class SmplSkeleton { kSmplx, kSmplh };
// The world axis that points up in `poses[0:3]` and `trans`. BEAT2 is Y-up (the SMPL-X
// model's own frame); AMASS is Z-up (io::AmassZUpToYUp converts).
enum class UpAxis { kY, kZ };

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
  SmplSkeleton source_skeleton = SmplSkeleton::kSmplx;
  UpAxis up_axis = UpAxis::kY;

  int frames() const { return static_cast<int>(poses.rows()); }
  double duration_s() const { return frames() / fps; }
  // Frames [begin, end) (0 <= begin <= end <= frames(); the caller checks): poses and, when
  // present, trans; the per-sequence members (betas, model, gender, skeleton, axis) copied.
  SmplxMotion Slice(int begin, int end) const {
    SmplxMotion out = *this;
    out.poses = poses.middleRows(begin, end - begin);
    if (trans.rows() > 0) out.trans = trans.middleRows(begin, end - begin);
    return out;
  }
};

}  // namespace ikeer::io
