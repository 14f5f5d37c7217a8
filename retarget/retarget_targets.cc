#include "retarget/retarget_targets.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"
#include "retarget/contact_weights.h"
#include "retarget/foot_pinning.h"
#include "retarget/root_smoothing.h"

namespace ikeer::retarget {
namespace {

double Quantile(std::vector<double>* v, double q) {
  std::sort(v->begin(), v->end());
  const double pos = q * static_cast<double>(v->size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v->size() - 1);
  return (*v)[lo] + (pos - static_cast<double>(lo)) * ((*v)[hi] - (*v)[lo]);
}

// R_z(ψ) · R_calib with ψ the heading (yaw of the x axis) of R · R_calibᵀ: the foot turned as
// the human's, flat as at calibration.
Eigen::Matrix3d LevelFoot(const Eigen::Matrix3d& R_WF, const Eigen::Matrix3d& R_WF_calib) {
  const Eigen::Vector3d x = (R_WF * R_WF_calib.transpose()).col(0);
  const double psi = std::atan2(x.y(), x.x());
  return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_WF_calib;
}

}  // namespace

RetargetTargets::RetargetTargets(double fps, int frames, int num_keypoints)
    : fps_(fps),
      frames_(frames),
      num_keypoints_(num_keypoints),
      p_W_(static_cast<size_t>(frames) * static_cast<size_t>(num_keypoints),
           Eigen::Vector3d::Zero()),
      R_WF_(static_cast<size_t>(frames) * static_cast<size_t>(num_keypoints),
            Eigen::Matrix3d::Identity()),
      R_WR_(static_cast<size_t>(frames), Eigen::Matrix3d::Identity()) {}

size_t RetargetTargets::Index(int t, int k) const {
  if (t < 0 || t >= frames_ || k < 0 || k >= num_keypoints_) {
    throw Error("RetargetTargets: frame " + std::to_string(t) + ", keypoint " + std::to_string(k) +
                " is out of range (" + std::to_string(frames_) + " frames, " +
                std::to_string(num_keypoints_) + " keypoints)");
  }
  return static_cast<size_t>(t) * static_cast<size_t>(num_keypoints_) + static_cast<size_t>(k);
}

size_t RetargetTargets::FrameIndex(int t) const {
  if (t < 0 || t >= frames_) {
    throw Error("RetargetTargets: frame " + std::to_string(t) + " is out of range (" +
                std::to_string(frames_) + " frames)");
  }
  return static_cast<size_t>(t);
}

RetargetTargets ComputeRetargetTargets(const KeypointMap& map, const HumanScaling& scaling,
                                       const HumanKeypoints& human, const FootContacts& contacts,
                                       const TargetOptions& options) {
  const int T = human.num_frames();
  const int K = map.num_keypoints();
  for (const Keypoint& kp : map.keypoints()) {
    if (!human.has_joint(kp.human_joint)) {
      throw Error("keypoint map " + map.path().string() + ": keypoint '" + kp.name +
                  "' needs SMPL-X joint '" + std::string(SmplxJointName(kp.human_joint)) +
                  "', which the human FK did not compute");
    }
  }
  if (contacts.contacts.rows() != T || contacts.contacts.cols() != 2) {
    throw Error("ComputeRetargetTargets: contacts are " + std::to_string(contacts.contacts.rows()) +
                "x" + std::to_string(contacts.contacts.cols()) + ", the motion has " +
                std::to_string(T) + " frames (need Tx2)");
  }
  if (scaling.chains.size() != map.chains().size()) {
    throw Error("ComputeRetargetTargets: the scaling has " + std::to_string(scaling.chains.size()) +
                " chains, keypoint map " + map.path().string() + " has " +
                std::to_string(map.chains().size()));
  }
  if (scaling.segment_calibration.size() != static_cast<size_t>(K)) {
    throw Error("ComputeRetargetTargets: the scaling has " +
                std::to_string(scaling.segment_calibration.size()) +
                " segment calibrations, keypoint map " + map.path().string() + " has " +
                std::to_string(K) + " keypoints (make it with ComputeHumanScaling)");
  }

  RetargetTargets out(human.fps(), T, K);
  const std::vector<Keypoint>& kps = map.keypoints();
  const int root_joint = kps[static_cast<size_t>(map.root())].human_joint;
  // The root joint's orientation, low-passed (root_smoothing.h): everything hanging from it —
  // the root the robot inherits, the rigid hips and torso — follows the smoothed one.
  const std::vector<Eigen::Matrix3d> R_WJroot = SmoothRootOrientation(
      human, root_joint, RootSmoothingHalfWidth(options.root_smoothing_s, human.fps()));
  const auto orientation = [&](int t, int j) -> const Eigen::Matrix3d& {
    return j == root_joint ? R_WJroot[static_cast<size_t>(t)] : human.orientation(t, j);
  };
  for (int t = 0; t < T; ++t) {
    out.mutable_root_rotation(t) = orientation(t, root_joint) * map.R_JR();
    for (int k = 0; k < K; ++k) {
      const Keypoint& kp = kps[static_cast<size_t>(k)];
      out.mutable_rotation(t, k) = orientation(t, kp.human_joint) * kp.R_JF;
      Eigen::Vector3d& p = out.mutable_position(t, k);
      switch (kp.offset) {
        case Keypoint::Offset::kRoot:
          p = scaling.root_scale * human.position(t, kp.human_joint);
          break;
        case Keypoint::Offset::kScaled: {
          // The human segment, turned in its parent joint's frame by the calibration R_cal
          // (rest limb -> robot calibration limb), then scaled by its chain.
          const int pj = kps[static_cast<size_t>(kp.parent)].human_joint;
          const Eigen::Matrix3d& R_WJp = orientation(t, pj);
          const Eigen::Vector3d v_W = human.position(t, kp.human_joint) - human.position(t, pj);
          p = out.position(t, kp.parent) +
              scaling.chains[static_cast<size_t>(kp.chain)].scale *
                  (R_WJp * (scaling.segment_calibration[static_cast<size_t>(k)] *
                            (R_WJp.transpose() * v_W)));
          break;
        }
        case Keypoint::Offset::kRigid:
          p = out.position(t, kp.parent) + out.rotation(t, kp.parent) * kp.p_FparentP;
          break;
      }
    }
  }

  // Ground: one vertical shift puts the anchors' soles on z = 0 where the feet are planted.
  std::vector<double> planted;
  std::vector<double> all;
  bool has_anchor = false;
  for (int k = 0; k < K; ++k) {
    const Keypoint& kp = kps[static_cast<size_t>(k)];
    if (kp.contact_side < 0) continue;
    has_anchor = true;
    for (int t = 0; t < T; ++t) {
      const double d = out.position(t, k).z() - kp.sole_height;
      all.push_back(d);
      if (contacts.contacts(t, kp.contact_side) > 0.5) planted.push_back(d);
    }
  }
  double shift = 0.0;
  if (!planted.empty()) {
    out.anchor_samples = static_cast<int>(planted.size());
    shift = Quantile(&planted, 0.5);
  } else if (has_anchor && !all.empty()) {
    out.ground_from_contacts = false;
    out.anchor_samples = static_cast<int>(all.size());
    shift = Quantile(&all, 0.05);
  } else {
    out.ground_from_contacts = false;
    shift = scaling.root_scale * contacts.ground_z;
  }
  out.ground_shift_z = shift;
  for (int t = 0; t < T; ++t) {
    for (int k = 0; k < K; ++k) out.mutable_position(t, k).z() -= shift;
  }

  // Planted feet held where they were put down (foot_pinning.h), then grounded: on the floor
  // and level, faded in by the ramped weights.
  const int ramp = ContactRampHalfWidth(options.contact_ramp_s, human.fps());
  if (options.pin_feet) PinPlantedFeet(map, contacts.contacts, ramp, &out);
  out.contact_weights = RampContactWeights(contacts.contacts, ramp);
  if (options.ground_feet) {
    for (int k = 0; k < K; ++k) {
      const Keypoint& kp = kps[static_cast<size_t>(k)];
      if (kp.contact_side < 0) continue;
      for (int t = 0; t < T; ++t) {
        const double w = out.contact_weights(t, kp.contact_side);
        if (w <= 0.0) continue;
        Eigen::Vector3d& p = out.mutable_position(t, k);
        p.z() = (1.0 - w) * p.z() + w * kp.sole_height;
        Eigen::Matrix3d& R = out.mutable_rotation(t, k);
        const Eigen::Quaterniond q_human(R);
        const Eigen::Quaterniond q_level(LevelFoot(R, kp.R_WF_calib));
        R = q_human.slerp(w, q_level).normalized().toRotationMatrix();
      }
    }
  }
  return out;
}

}  // namespace ikeer::retarget
