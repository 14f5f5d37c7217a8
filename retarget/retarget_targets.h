// Per-frame robot targets built from one human sequence: where each keypoint's robot point
// should be and how each keypoint's rotation link should be oriented, in the robot's world
// frame W with the floor at z = 0, plus the root orientation the robot inherits from the human.
// Both retargeting stages (ik_init, ikeer_refine) track these; the metrics (G_MPJPE) compare
// the robot against them.
//
//   const FootContacts contacts = DetectFootContacts(human);
//   const HumanScaling scaling = ComputeHumanScaling(map, human.skeleton());
//   const RetargetTargets targets = ComputeRetargetTargets(map, scaling, human, contacts);
//   targets.position(t, k);  targets.rotation(t, k);  targets.root_rotation(t);
//
// Construction, frame by frame, keypoints in map order (parents first; see keypoint_map.h):
//   R*_WF(k)  = R_WJ_k(t) · R_JF(k)                    every keypoint
//   R_WR      = R_WJ_root(t) · R_JR                    the root's orientation (not solved for;
//               R_WJ_root low-passed over TargetOptions::root_smoothing_s, root_smoothing.h)
//   p*(root)  = s_root · p_WJ_root(t)
//   p*(k)     = p*(parent) + s_chain · R_WJp(t) R_cal(k) R_WJp(t)ᵀ (p_WJ_k(t) − p_WJ_parent(t))
//                                                                     chain: <c>
//               (R_WJp: the parent keypoint's human joint orientation; R_cal: the subject's
//               segment calibration, segment_calibration.h, so the rest pose maps onto the
//               robot's calibration pose and a level human stance gives level ankle targets)
//   p*(k)     = p*(parent) + R*_WF(parent) · p_FparentP(k)           chain: rigid
// Ground: every target is then lowered by one constant shift Δz chosen so the robot's soles
// meet the floor z = 0 where the human's feet are planted. The anchors are the keypoints on a
// robot foot; on the frames where that foot is in contact (FootContacts), an anchor's target
// should sit at its sole height (its height above the sole with the foot flat), so
//   Δz = median over anchors k and their contact frames t of (p*_z(t, k) − sole_height(k)).
// Without contact frames Δz uses the 5th percentile over all frames instead; a map without
// anchors falls back to s_root · human ground height (FootContacts::ground_z).
// Grounded contact (TargetOptions::ground_feet, default on): on a planted foot the robot's sole
// rests on the floor, level, whatever the scaled human ankle does (its height varies ~3 cm on
// contact frames and its roll reaches −12° on real capture, which would push the sole through
// the floor or the ankle roll to its limit). With w(t) the foot's ramped contact weight
// (contact_weights.h, ramp TargetOptions::contact_ramp_s), every anchor k on that foot gets
//   p*_z(t, k)  ← (1 − w) · p*_z(t, k) + w · sole_height(k)          (sole on z = 0)
//   R*_WF(t, k) ← slerp(R*_WF(t, k), R_z(ψ) · R_WF(calib, k), w)      (foot level)
// with ψ the heading of R*_WF(t, k) · R_WF(calib, k)ᵀ (the human's foot yaw); x and y stay the
// scaled human's, unless pinned: with TargetOptions::pin_feet (default on) a planted foot's
// x, y and yaw are held at the plant's (foot_pinning.h), applied before grounding. Because w
// ramps, the targets move continuously across a contact change.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/ground_contact.h"
#include "retarget/human_fk.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"

namespace ikeer::retarget {

class RetargetTargets {
 public:
  RetargetTargets() = default;
  RetargetTargets(double fps, int frames, int num_keypoints);

  double fps() const { return fps_; }
  int frames() const { return frames_; }
  int num_keypoints() const { return num_keypoints_; }

  const Eigen::Vector3d& position(int t, int k) const { return p_W_[Index(t, k)]; }
  const Eigen::Matrix3d& rotation(int t, int k) const { return R_WF_[Index(t, k)]; }
  const Eigen::Matrix3d& root_rotation(int t) const { return R_WR_[FrameIndex(t)]; }
  Eigen::Vector3d& mutable_position(int t, int k) { return p_W_[Index(t, k)]; }
  Eigen::Matrix3d& mutable_rotation(int t, int k) { return R_WF_[Index(t, k)]; }
  Eigen::Matrix3d& mutable_root_rotation(int t) { return R_WR_[FrameIndex(t)]; }
  // The num_keypoints() targets of frame t, contiguous (for the IK solver).
  const Eigen::Vector3d* positions(int t) const { return &p_W_[Index(t, 0)]; }
  const Eigen::Matrix3d* rotations(int t) const { return &R_WF_[Index(t, 0)]; }

  double ground_shift_z = 0.0;  // Δz subtracted from every target (m)
  // (T, 2) ramped contact weights w(t, side) of the feet (contact_weights.h): what grounded
  // the foot targets, and what the contact losses weigh their frames by.
  Eigen::MatrixXd contact_weights;
  bool ground_from_contacts = true;  // Δz came from contact frames (not a fallback)
  int anchor_samples = 0;            // (frame, anchor) pairs that decided Δz

 private:
  size_t Index(int t, int k) const;
  size_t FrameIndex(int t) const;

  double fps_ = 30.0;
  int frames_ = 0;
  int num_keypoints_ = 0;
  std::vector<Eigen::Vector3d> p_W_;   // frame-major: [t · K + k]
  std::vector<Eigen::Matrix3d> R_WF_;  // frame-major
  std::vector<Eigen::Matrix3d> R_WR_;  // per frame
};

// How the targets are grounded and smoothed (the job's `retarget:` section: ground_feet,
// pin_feet, contact_ramp_s, root_smoothing_s).
struct TargetOptions {
  bool ground_feet = true;        // planted feet: sole on the floor and level (above)
  bool pin_feet = true;           // planted feet held still horizontally (foot_pinning.h)
  double root_smoothing_s = 0.2;  // the root joint's orientation low-passed (root_smoothing.h)
  double contact_ramp_s = 0.2;    // contact weights ramp over this many seconds around a change
};

// Throws Error when `human` lacks a joint the map uses or `contacts` has the wrong shape.
RetargetTargets ComputeRetargetTargets(const KeypointMap& map, const HumanScaling& scaling,
                                       const HumanKeypoints& human, const FootContacts& contacts,
                                       const TargetOptions& options = {});

}  // namespace ikeer::retarget
