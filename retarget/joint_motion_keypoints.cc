#include "retarget/joint_motion_keypoints.h"

#include <Eigen/Geometry>
#include <cmath>

#include "io/error.h"
#include "retarget/frame_conversion.h"

namespace ikeer::retarget {
namespace {

namespace sj = smplx_joint;

// The joint whose rest bone direction defines C_j (see the header), or -1 for C = I. A wrist
// is handled by its caller (it copies its elbow's).
int LimbChild(int j) {
  switch (j) {
    case sj::kLeftCollar:
      return sj::kLeftShoulder;
    case sj::kRightCollar:
      return sj::kRightShoulder;
    case sj::kLeftShoulder:
      return sj::kLeftElbow;
    case sj::kRightShoulder:
      return sj::kRightElbow;
    case sj::kLeftElbow:
      return sj::kLeftWrist;
    case sj::kRightElbow:
      return sj::kRightWrist;
    case sj::kLeftHip:
      return sj::kLeftKnee;
    case sj::kRightHip:
      return sj::kRightKnee;
    case sj::kLeftKnee:
      return sj::kLeftAnkle;
    case sj::kRightKnee:
      return sj::kRightAnkle;
    default:
      return -1;
  }
}

std::vector<int> BodyJoints() {
  std::vector<int> v(kSmplxNumBodyJoints);
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) v[j] = j;
  return v;
}

// C_j in W for every body joint (see the header): the SMPL-X neutral rest bone of a limb joint
// turned onto the source's; identity elsewhere, a wrist its elbow's.
std::vector<Eigen::Matrix3d> RestCorrections(const io::JointMotion& motion,
                                             const std::vector<int>& src) {
  const SmplxSkeleton& neutral = SmplxSkeleton::Neutral();
  std::vector<Eigen::Matrix3d> C(kSmplxNumBodyJoints, Eigen::Matrix3d::Identity());
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    const int c = LimbChild(j);
    if (c < 0) continue;
    const Eigen::Vector3d d_smplx = SmplxToRobotPosition(neutral.rest_offset(c));
    const Eigen::Vector3d d_source = motion.rest_p_WJ[static_cast<size_t>(src[c])] -
                                     motion.rest_p_WJ[static_cast<size_t>(src[j])];
    if (d_smplx.norm() < 1e-6 || d_source.norm() < 1e-6) continue;  // no bone: nothing to turn
    C[j] = Eigen::Quaterniond::FromTwoVectors(d_smplx, d_source).toRotationMatrix();
  }
  C[sj::kLeftWrist] = C[sj::kLeftElbow];
  C[sj::kRightWrist] = C[sj::kRightElbow];
  return C;
}

}  // namespace

SmplxSkeleton MappedRestSkeleton(const io::JointMotion& motion, const std::vector<int>& source_of,
                                 const std::string& source) {
  const SmplxSkeleton& neutral = SmplxSkeleton::Neutral();
  const std::vector<Eigen::Matrix3d> C = RestCorrections(motion, source_of);
  // The source's bones held the way SMPL-X's rest pose holds them: each bone turned back by its
  // parent joint's correction (C_pᵀ; lengths kept), so every later stage sees a rest skeleton
  // whose pose matches the keypoints' orientations (R_WJ = I at this rest).
  std::vector<Eigen::Vector3d> p_W(kSmplxNumJoints);
  SmplxSkeleton::RestJoints J_S;
  for (int j = 0; j < kSmplxNumJoints; ++j) {
    if (j < kSmplxNumBodyJoints && source_of[j] >= 0) {
      const Eigen::Vector3d& here = motion.rest_p_WJ[static_cast<size_t>(source_of[j])];
      if (j == 0) {
        p_W[j] = here;
      } else {
        const int p = SmplxParent(j);
        const Eigen::Vector3d& there = motion.rest_p_WJ[static_cast<size_t>(source_of[p])];
        p_W[j] = p_W[p] + C[p].transpose() * (here - there);
      }
      J_S[j] = RobotToSmplxPosition(p_W[j]);
    } else {
      J_S[j] = J_S[SmplxParent(j)] + neutral.rest_offset(j);
    }
  }
  return SmplxSkeleton(J_S, "rest pose of " + source + " (held as SMPL-X's)");
}

HumanKeypoints MapJointMotion(const io::JointMotion& motion, const SkeletonMap& map,
                              const std::string& source) {
  const std::vector<int> body = BodyJoints();
  const std::vector<int> src = map.Resolve(motion.names, body, source);
  if (motion.rest_p_WJ.size() != motion.names.size()) {
    throw Error(source +
                ": the motion has no rest pose (needed to relate its joint "
                "orientations to SMPL-X's)");
  }
  if (!(motion.fps > 0) || !std::isfinite(motion.fps)) {
    throw Error(source + ": frame rate " + std::to_string(motion.fps) + " is not a rate");
  }
  const SmplxSkeleton skeleton = MappedRestSkeleton(motion, src, source);

  const std::vector<Eigen::Matrix3d> C = RestCorrections(motion, src);

  HumanKeypoints out(motion.fps, motion.num_frames, skeleton, body);
  for (int t = 0; t < motion.num_frames; ++t) {
    for (int j : body) {
      const int s = src[j];
      const Eigen::Vector3d& p = motion.position(t, s);
      const Eigen::Matrix3d& R = motion.orientation(t, s);
      if (!p.allFinite() || !R.allFinite()) {
        throw Error(source + ": joint '" + motion.names[s] + "' is not finite at frame " +
                    std::to_string(t));
      }
      out.mutable_position(t, j) = p;
      out.mutable_orientation(t, j) = R * C[j];
    }
  }
  return out;
}

}  // namespace ikeer::retarget
