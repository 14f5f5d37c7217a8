#include "retarget/human_fk.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "io/amass_motion.h"
#include "io/error.h"
#include "retarget/frame_conversion.h"
#include "retarget/rotation.h"

namespace ikeer::retarget {
namespace {

// Names the first non-finite entry of `m` (a (T, cols) matrix called `what`).
void CheckFinite(const Eigen::MatrixXd& m, const std::string& what) {
  if (m.allFinite()) return;
  for (Eigen::Index t = 0; t < m.rows(); ++t) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(t, c))) {
        throw Error("human FK: SmplxMotion." + what + " frame " + std::to_string(t) + " column " +
                    std::to_string(c) + " is not finite");
      }
    }
  }
}

}  // namespace

HumanKeypoints::HumanKeypoints(double fps, int num_frames, SmplxSkeleton skeleton,
                               std::vector<int> joints)
    : HumanKeypoints(fps, num_frames, std::move(skeleton), std::move(joints), NoFill{}) {
  // NaN until someone writes them, so a slot that was skipped cannot pass for data.
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::fill(p_WJ_.begin(), p_WJ_.end(), Eigen::Vector3d::Constant(kNaN));
  std::fill(R_WJ_.begin(), R_WJ_.end(), Eigen::Matrix3d::Constant(kNaN));
}

HumanKeypoints::HumanKeypoints(double fps, int num_frames, SmplxSkeleton skeleton,
                               std::vector<int> joints, NoFill)
    : fps_(fps),
      num_frames_(num_frames),
      skeleton_(std::move(skeleton)),
      joints_(std::move(joints)) {
  if (num_frames_ < 0) throw Error("HumanKeypoints: negative frame count");
  slot_.fill(-1);
  for (size_t k = 0; k < joints_.size(); ++k) {
    const int j = joints_[k];
    if (j < 0 || j >= kSmplxNumJoints || (k > 0 && j <= joints_[k - 1])) {
      throw Error("HumanKeypoints: joint list must be ascending indices in [0, 55) (entry " +
                  std::to_string(k) + " is " + std::to_string(j) + ")");
    }
    const int parent = SmplxParent(j);
    if (parent >= 0 && slot_[parent] < 0) {
      throw Error("HumanKeypoints: joint " + std::string(SmplxJointName(j)) +
                  " is listed without its parent " + std::string(SmplxJointName(parent)));
    }
    slot_[j] = static_cast<int>(k);
  }
  // Eigen's fixed-size types have no-op default constructors: this only reserves the memory.
  const size_t n = static_cast<size_t>(num_frames_) * joints_.size();
  p_WJ_.resize(n);
  R_WJ_.resize(n);
}

HumanKeypoints HumanKeypoints::Slice(int begin, int end) const {
  if (begin < 0 || end < begin || end > num_frames_) {
    throw Error("HumanKeypoints: frames [" + std::to_string(begin) + ", " + std::to_string(end) +
                ") outside [0, " + std::to_string(num_frames_) + "]");
  }
  HumanKeypoints out(fps_, end - begin, skeleton_, joints_, NoFill{});
  const size_t S = joints_.size();
  std::copy(p_WJ_.begin() + begin * S, p_WJ_.begin() + end * S, out.p_WJ_.begin());
  std::copy(R_WJ_.begin() + begin * S, R_WJ_.begin() + end * S, out.R_WJ_.begin());
  return out;
}

int HumanKeypoints::slot(int j) const {
  if (!has_joint(j)) ThrowBadIndex(0, j);
  return slot_[j];
}

void HumanKeypoints::ThrowBadIndex(int t, int j) const {
  if (j < 0 || j >= kSmplxNumJoints) {
    throw Error("HumanKeypoints: joint index " + std::to_string(j) + " outside [0, 55)");
  }
  if (slot_[j] < 0) {
    throw Error("HumanKeypoints: joint " + std::to_string(j) + " (" +
                std::string(SmplxJointName(j)) +
                ") was not computed (see HumanFkOptions: hands / face / extra_joints)");
  }
  throw Error("HumanKeypoints: frame " + std::to_string(t) + " outside [0, " +
              std::to_string(num_frames_) + ")");
}

std::vector<int> SelectHumanJoints(const HumanFkOptions& options) {
  std::array<bool, kSmplxNumJoints> wanted{};
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) wanted[j] = true;
  for (int j = kSmplxNumBodyJoints; j < kSmplxNumJoints; ++j) {
    wanted[j] = (options.hands && IsSmplxHandJoint(j)) || (options.face && IsSmplxFaceJoint(j));
  }
  for (int j : options.extra_joints) {
    if (j < 0 || j >= kSmplxNumJoints) {
      throw Error("HumanFkOptions.extra_joints: joint index " + std::to_string(j) +
                  " outside [0, 55)");
    }
    for (int a = j; a >= 0; a = SmplxParent(a)) wanted[a] = true;
  }
  std::vector<int> joints;
  for (int j = 0; j < kSmplxNumJoints; ++j) {
    if (wanted[j]) joints.push_back(j);
  }
  return joints;
}

HumanKeypoints ComputeHumanKeypoints(const io::SmplxMotion& motion, const SmplxSkeleton& skeleton,
                                     const HumanFkOptions& options) {
  if (motion.up_axis == io::UpAxis::kZ) {
    // AMASS: into SMPL-X's Y-up world about this skeleton's rest pelvis (io/amass_motion.h).
    return ComputeHumanKeypoints(io::AmassZUpToYUp(motion, skeleton.rest_position(0)), skeleton,
                                 options);
  }
  const Eigen::Index T = motion.poses.rows();
  if (motion.poses.cols() != kSmplxPoseSize) {
    throw Error("human FK: SmplxMotion.poses has " + std::to_string(motion.poses.cols()) +
                " columns, expected 165 (55 joints x axis-angle)");
  }
  if (motion.trans.rows() != T || motion.trans.cols() != 3) {
    throw Error("human FK: SmplxMotion.trans is (" + std::to_string(motion.trans.rows()) + ", " +
                std::to_string(motion.trans.cols()) + "), expected (" + std::to_string(T) +
                ", 3) to match poses");
  }
  if (!(motion.fps > 0.0) || !std::isfinite(motion.fps)) {
    throw Error("human FK: SmplxMotion.fps is " + std::to_string(motion.fps) +
                ", expected a positive frame rate");
  }
  CheckFinite(motion.poses, "poses");
  CheckFinite(motion.trans, "trans");

  const std::vector<int> joints = SelectHumanJoints(options);
  HumanKeypoints out(motion.fps, static_cast<int>(T), skeleton, joints, HumanKeypoints::NoFill{});

  std::array<int, kSmplxNumJoints> parent;
  for (int j = 0; j < kSmplxNumJoints; ++j) parent[j] = SmplxParent(j);
  const SmplxSkeleton::RestJoints& offset_S = skeleton.rest_offsets();

  // Transposed once so each frame's 165 pose values are contiguous.
  const Eigen::Matrix<double, kSmplxPoseSize, Eigen::Dynamic> poses_T = motion.poses.transpose();
  // Per-frame global transforms in the SMPL-X frame, before trans; indexed by joint.
  std::array<Eigen::Matrix3d, kSmplxNumJoints> R_SJ;
  std::array<Eigen::Vector3d, kSmplxNumJoints> p_SJ;
  const size_t n = joints.size();
  Eigen::Vector3d* p_out = out.p_WJ_.data();
  Eigen::Matrix3d* R_out = out.R_WJ_.data();
  for (Eigen::Index t = 0; t < T; ++t, p_out += n, R_out += n) {
    const double* pose = poses_T.col(t).data();
    const Eigen::Vector3d trans_S = motion.trans.row(t).transpose();
    for (size_t k = 0; k < n; ++k) {
      const int j = joints[k];
      const Eigen::Matrix3d R_PJ =
          AxisAngleToRotation(Eigen::Map<const Eigen::Vector3d>(pose + 3 * j));
      if (j == 0) {
        R_SJ[0] = R_PJ;
        p_SJ[0] = offset_S[0];
      } else {
        const int p = parent[j];
        R_SJ[j].noalias() = R_SJ[p] * R_PJ;
        p_SJ[j].noalias() = R_SJ[p] * offset_S[j];
        p_SJ[j] += p_SJ[p];
      }
      p_out[k] = SmplxToRobotPosition(p_SJ[j] + trans_S);
      R_out[k] = SmplxToRobotOrientation(R_SJ[j]);
    }
  }
  return out;
}

}  // namespace ikeer::retarget
