// Forward kinematics of SMPL-X poses (BEAT2's axis-angle `poses` and `trans`) to the global
// joint positions and orientations that retargeting tracks, expressed in the robot's Z-up
// world frame.
//
// SMPL-X's rule, exactly (smplx `batch_rigid_transform`), in the SMPL-X world frame S:
//   X_S0 = (R(poses[0:3]), J_0)                       root rotates about the rest pelvis
//   X_Sj = X_S,parent(j) · (R(poses[3j:3j+3]), J_j − J_parent(j))
//   p_SJ = translation(X_Sj) + trans,   R_SJ = rotation(X_Sj)
// then the proper change of frame (frame_conversion.h): p_WJ = R_WS p_SJ, R_WJ = R_WS R_SJ R_WSᵀ.
// With zero pose and zero trans the result is the rest skeleton, converted (R_WJ = I).
//
// Speed: one pass over frames, joints in topological order, fixed-size Eigen; single-threaded
// on purpose (the runner parallelises over sequences). Measured on one core: ~0.25-0.4 M
// frames/s for all 55 joints, ~1 M frames/s for the 22 body joints (a 6.5 M-frame corpus costs
// well under a minute of CPU).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "io/smplx_motion.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {

class HumanKeypoints;
struct HumanFkOptions;
HumanKeypoints ComputeHumanKeypoints(const io::SmplxMotion& motion, const SmplxSkeleton& skeleton,
                                     const HumanFkOptions& options);

// Which joints to compute. The 22 body joints (0–21) are always computed; any joint asked for
// brings its ancestors along.
struct HumanFkOptions {
  bool hands = true;  // the 30 finger joints, 25–54
  bool face = true;   // jaw and eyes, 22–24
  // Further joints regardless of the two flags, e.g. {28, 43} (the middle-finger roots, as palm
  // keypoints) with hands = false.
  std::vector<int> extra_joints;

  static HumanFkOptions BodyOnly() { return HumanFkOptions{false, false, {}}; }
};

// Global joint positions p_WJ (m) and orientations R_WJ of one sequence in the robot's world
// frame (Z-up, +X forward, +Y left), for a subset of the 55 SMPL-X joints.
//
// Layout: frame-major, one slot per computed joint: element [t · num_slots() + slot(j)] of
// positions() / orientations(). Use position(t, j) and orientation(t, j); asking for a joint
// that was not computed throws Error.
class HumanKeypoints {
 public:
  // Arrays start as NaN. `joints` must be ascending and hold every listed joint's parent.
  HumanKeypoints(double fps, int num_frames, SmplxSkeleton skeleton, std::vector<int> joints);

  double fps() const { return fps_; }
  int num_frames() const { return num_frames_; }
  // The rest skeleton the FK ran on (rest joints in the SMPL-X frame, bone lengths).
  const SmplxSkeleton& skeleton() const { return skeleton_; }
  // Computed joints, ascending (hence parents before children).
  const std::vector<int>& joints() const { return joints_; }
  bool has_joint(int j) const { return j >= 0 && j < kSmplxNumJoints && slot_[j] >= 0; }
  int num_slots() const { return static_cast<int>(joints_.size()); }
  int slot(int j) const;

  const Eigen::Vector3d& position(int t, int j) const { return p_WJ_[Index(t, j)]; }
  const Eigen::Matrix3d& orientation(int t, int j) const { return R_WJ_[Index(t, j)]; }
  Eigen::Vector3d& mutable_position(int t, int j) { return p_WJ_[Index(t, j)]; }
  Eigen::Matrix3d& mutable_orientation(int t, int j) { return R_WJ_[Index(t, j)]; }

  const std::vector<Eigen::Vector3d>& positions() const { return p_WJ_; }
  const std::vector<Eigen::Matrix3d>& orientations() const { return R_WJ_; }

  // Frames [begin, end) as keypoints of their own (same joints and skeleton). Throws Error for
  // a range outside [0, num_frames()].
  HumanKeypoints Slice(int begin, int end) const;

 private:
  // The FK writes the arrays directly (no per-element index checks on the hot path).
  friend HumanKeypoints ComputeHumanKeypoints(const io::SmplxMotion&, const SmplxSkeleton&,
                                              const HumanFkOptions&);

  struct NoFill {};
  // As the public constructor, but leaves the arrays unset (the FK writes every element).
  HumanKeypoints(double fps, int num_frames, SmplxSkeleton skeleton, std::vector<int> joints,
                 NoFill);

  size_t Index(int t, int j) const {
    if (t < 0 || t >= num_frames_ || !has_joint(j)) ThrowBadIndex(t, j);
    return static_cast<size_t>(t) * joints_.size() + static_cast<size_t>(slot_[j]);
  }
  [[noreturn]] void ThrowBadIndex(int t, int j) const;

  double fps_;
  int num_frames_;
  SmplxSkeleton skeleton_;
  std::vector<int> joints_;
  std::array<int, kSmplxNumJoints> slot_;
  std::vector<Eigen::Vector3d> p_WJ_;
  std::vector<Eigen::Matrix3d> R_WJ_;
};

// The joints HumanFkOptions selects, closed under ancestors, ascending. Throws Error for an
// extra joint outside [0, 55).
std::vector<int> SelectHumanJoints(const HumanFkOptions& options);

// FK of a whole sequence on `skeleton`. A Z-up motion (AMASS: motion.up_axis = kZ) is first
// re-expressed Y-up about this skeleton's rest pelvis (io::AmassZUpToYUp). Throws Error when poses
// is not (T, 165), trans not (T, 3), fps not positive, or a value is not finite (naming the frame
// and column).
HumanKeypoints ComputeHumanKeypoints(const io::SmplxMotion& motion, const SmplxSkeleton& skeleton,
                                     const HumanFkOptions& options = {});

}  // namespace ikeer::retarget
