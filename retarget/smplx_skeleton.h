// The SMPL-X kinematic tree (55 joints, fixed names and parents) and a rest skeleton on it:
// the rest joint positions J (SMPL-X model frame, metres) that human FK rotates about.
//
// The tree is the same for every subject; the rest joints depend on the body shape. The
// neutral mean-shape skeleton of smplx_skeleton.csv (zero betas) is compiled in as the
// documented fallback; an exact per-subject skeleton comes from SmplxBodyModel (a user-supplied
// SMPL-X model file and the sequence's betas).
//
// Parents always precede children in SMPL-X's joint order, so a single ascending loop visits
// the tree in topological order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>

namespace ikeer::retarget {

inline constexpr int kSmplxNumJoints = 55;
// Joints 0–21 (pelvis … right_wrist): the body without jaw, eyes and fingers.
inline constexpr int kSmplxNumBodyJoints = 22;
// Axis-angle values per frame in BEAT2's `poses` (55 × 3).
inline constexpr int kSmplxPoseSize = 3 * kSmplxNumJoints;

// Joint indices that other code names directly (the full table is in smplx_skeleton.cc).
namespace smplx_joint {
enum : int {
  kPelvis = 0,
  kLeftHip = 1,
  kRightHip = 2,
  kSpine1 = 3,
  kLeftKnee = 4,
  kRightKnee = 5,
  kSpine2 = 6,
  kLeftAnkle = 7,
  kRightAnkle = 8,
  kSpine3 = 9,
  kLeftFoot = 10,
  kRightFoot = 11,
  kNeck = 12,
  kLeftCollar = 13,
  kRightCollar = 14,
  kHead = 15,
  kLeftShoulder = 16,
  kRightShoulder = 17,
  kLeftElbow = 18,
  kRightElbow = 19,
  kLeftWrist = 20,
  kRightWrist = 21,
  kJaw = 22,
  kLeftEye = 23,
  kRightEye = 24,
  kLeftHandFirst = 25,   // left_index1; left hand is 25–39
  kRightHandFirst = 40,  // right_index1; right hand is 40–54
};
}  // namespace smplx_joint

// Name of joint j as in smplx_skeleton.csv (e.g. "left_elbow", "left_eye_smplhf").
// Throws Error for j outside [0, 55).
std::string_view SmplxJointName(int j);
// Parent of joint j (−1 for the pelvis). Throws Error for j outside [0, 55).
int SmplxParent(int j);
// Index of the joint called `name`; throws Error naming it when there is none.
int SmplxJointIndex(std::string_view name);
inline bool IsSmplxHandJoint(int j) { return j >= smplx_joint::kLeftHandFirst && j < 55; }
inline bool IsSmplxFaceJoint(int j) {
  return j >= smplx_joint::kJaw && j <= smplx_joint::kRightEye;
}

// Rest joint positions on the SMPL-X tree, with the derived bone offsets and lengths.
// Immutable after construction; safe to share between threads.
class SmplxSkeleton {
 public:
  using RestJoints = std::array<Eigen::Vector3d, kSmplxNumJoints>;

  // The neutral mean-shape skeleton (smplx_skeleton.csv, figures kept exactly).
  static const SmplxSkeleton& Neutral();

  // From rest joint positions J_S (SMPL-X model frame). `source` says where they came from
  // (reports and error messages), e.g. "SMPLX_NEUTRAL_2020.npz (300 betas)".
  SmplxSkeleton(const RestJoints& J_S, std::string source);

  // Rest position of joint j in the SMPL-X model frame (not yet converted to the robot frame).
  const Eigen::Vector3d& rest_position(int j) const { return J_S_[Checked(j)]; }
  // J_j − J_parent(j) (SMPL-X frame); for the pelvis, its rest position (as SMPL-X's FK does).
  const Eigen::Vector3d& rest_offset(int j) const { return offset_S_[Checked(j)]; }
  // |J_j − J_parent(j)| in metres; 0 for the pelvis. Invariant under any rotation.
  double bone_length(int j) const { return j == 0 ? 0.0 : offset_S_[Checked(j)].norm(); }
  // All 55 at once, indexed by joint (unchecked; for loops over the whole tree).
  const RestJoints& rest_positions() const { return J_S_; }
  const RestJoints& rest_offsets() const { return offset_S_; }
  const std::string& source() const { return source_; }

 private:
  static int Checked(int j);

  RestJoints J_S_;
  RestJoints offset_S_;
  std::string source_;
};

}  // namespace ikeer::retarget
