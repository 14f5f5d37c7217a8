// The keypoint map of a robot <- SMPL-X retargeting (configs/keypoint_maps/*.yaml): which robot
// link or point tracks which human joint, how its target position is built from the human
// motion, and its position / rotation weights in each retargeting stage. Loaded once against a
// RobotDescription; everything the stages need per frame (orientation offsets, rigid offsets,
// robot segment lengths, sole heights) is derived here by forward kinematics.
//
//   const KeypointMap map = KeypointMap::Load("configs/keypoint_maps/g1_smplx.yaml", g1);
//   const std::vector<KeypointWeights> w = map.Weights("ik_init");   // one per keypoint
//   const Keypoint& knee = map.keypoint(map.KeypointIndex("left_knee"));
//
// File layout (unknown keys are errors; every Error names the file and the key at fault):
//   robot: unitree_g1_29dof          # must equal the RobotDescription's name
//   stages: [ik_init, refine]        # the weight sets every keypoint must give
//   calibration_pose: {<joint>: rad} # robot pose matching the SMPL-X rest pose; others are 0
//   root_scale: auto | <number>
//   chains: {<chain>: auto | <number>}
//   keypoints:                       # in order; a parent must be declared before its children;
//                                    # the first is the root: on the robot's root link, its
//                                    # human joint gives the root orientation
//     <name>:
//       human: <SMPL-X joint name>
//       robot: <URDF link or robot.yaml point>   # the tracked position (a link's origin)
//       robot_rotation: <URDF link>   # optional: the link whose orientation tracks the human
//                                     # joint's (default: the link of `robot`)
//       parent: <keypoint>            # every keypoint but the one root
//       chain: <chain> | rigid        # how the target position hangs from the parent's
//       weights: {<stage>: {position: w, rotation: w}}   # for every stage in `stages`
//   metrics:                         # the metrics' point sets, by keypoint name, parsed and
//     g_mpjpe: [...]                 # validated here, once, and read with metrics()
//     jerk: [...]                    # (retarget/metrics/metric_point_sets.h)
//     energy: [...]
//     align: [{keypoint: <name>, link: <link or point>, scale: root | <chain>}, ...]
//
// Conventions (frames: W robot world = Z-up world of HumanKeypoints, J a human joint frame,
// F the keypoint's rotation link, R the robot root body):
// - Calibration: the robot at `calibration_pose` with its root at the origin and R_WR = I is
//   the pose that matches the SMPL-X rest pose, at which every human joint has R_WJ = I. The
//   pose is only evaluated by FK, so it may lie outside the joint limits.
// - Orientation offset: R_JF = R_WJ(rest)ᵀ · R_WF(calib) = R_WF(calib), the orientation of the
//   robot link measured in the human joint frame, assumed constant. A frame's target is
//   R*_WF(t) = R_WJ(t) · R_JF; the root's orientation is R_WR(t) = R_WJ_root(t) · R_JR.
// - Target positions (retarget_targets.h), keypoint k with parent p:
//     root:          p*_k = s_root · p_WJ_k(t)   (then shifted so the soles meet the ground)
//     chain <c>:     p*_k = p*_p + s_c · R_WJp R_cal R_WJpᵀ (p_WJ_k(t) − p_WJ_p(t))   (human
//                    segment, turned by the subject's calibration R_cal so the rest limb is
//                    the robot's calibration limb (segment_calibration.h), scaled)
//     chain rigid:   p*_k = p*_p + R*_WFp(t) · p_FpK   (the robot's own calibration offset,
//                    carried by the parent's target orientation; for links the robot holds
//                    rigidly: pelvis -> hips, torso -> shoulders)
//   with s_c = Σ robot segment lengths / Σ human bone lengths over chain c (human_scaling.h),
//   unless `chains` gives a number.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_description.h"

namespace ikeer::retarget {

struct KeypointWeights {
  double position = 0.0;  // on ‖p* − p(q)‖² (m²)
  double rotation = 0.0;  // on ‖R* − R(q)‖²_F
};

// A chain of scaled segments sharing one human -> robot scale.
struct KeypointChain {
  std::string name;
  std::optional<double> scale;  // from the file; empty = auto (derived per subject)
  double robot_length = 0.0;    // Σ robot segment lengths at calibration (m)
  bool reaches_foot = false;    // holds a keypoint on a robot foot (legs: drive the root scale)
};

struct Keypoint {
  enum class Offset { kRoot, kRigid, kScaled };

  std::string name;
  int human_joint = -1;        // SMPL-X joint index
  std::string robot;           // as written in the file
  std::string robot_rotation;  // the rotation link (resolved default filled in)
  int parent = -1;             // keypoint index; -1 for the root
  Offset offset = Offset::kRoot;
  int chain = -1;                        // index into chains() for kScaled, else -1
  std::vector<KeypointWeights> weights;  // one per stage, in stages() order

  // --- resolved on the robot model ---
  int body = 0;                                    // body carrying the tracked point
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();  // the tracked point in that body
  int rotation_frame = 0;                          // model frame of robot_rotation
  // --- derived by FK at the calibration pose ---
  Eigen::Vector3d p_WP_calib = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WF_calib = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_JF = Eigen::Matrix3d::Identity();  // orientation offset (see above)
  // kRigid: the point in the parent's rotation link frame at calibration.
  Eigen::Vector3d p_FparentP = Eigen::Vector3d::Zero();
  double robot_segment_length = 0.0;  // |p_WP_calib − parent's| (0 for the root)
  // The robot.yaml foot (index into RobotDescription::feet) whose body carries the point, or
  // -1; such keypoints anchor the robot to the ground. sole_height: the point's height above
  // that foot's lowest contact point at calibration (the foot is flat there).
  int foot = -1;
  double sole_height = 0.0;
  // The contact column (0 left, 1 right) of that foot, from its robot.yaml name ("left" /
  // "right"); -1 when the keypoint is not on a foot or the foot has another name.
  int contact_side = -1;
};

class KeypointMap {
 public:
  KeypointMap() = default;  // an empty map (no keypoints); Load() makes real ones
  // Reads `yaml_path` and resolves it against `robot` (the map copies what it needs; `robot`
  // need not outlive it). Throws Error naming the file and the key, link, point or joint.
  static KeypointMap Load(const std::filesystem::path& yaml_path, const RobotDescription& robot);

  const std::filesystem::path& path() const { return path_; }
  const std::string& robot_name() const { return robot_name_; }
  const std::vector<std::string>& stages() const { return stages_; }
  const std::vector<Keypoint>& keypoints() const { return keypoints_; }
  const Keypoint& keypoint(int k) const { return keypoints_.at(static_cast<size_t>(k)); }
  int num_keypoints() const { return static_cast<int>(keypoints_.size()); }
  int root() const { return root_; }  // index of the root keypoint (always 0: declared first)
  const std::vector<KeypointChain>& chains() const { return chains_; }
  std::optional<double> root_scale() const { return root_scale_; }  // empty = auto

  // The calibration pose in the robot's q order, and the root orientation offset R_JR.
  const Eigen::VectorXd& calibration_q() const { return calibration_q_; }
  const Eigen::Matrix3d& R_JR() const { return R_JR_; }

  // The point sets of the metrics (the file's `metrics:` section, metric_point_sets.h), parsed
  // once by Load: every stage, `ikeer eval` and the viewer read them here (through the job's
  // RetargetSetup), never from the file again.
  const MetricPointSets& metrics() const { return metrics_; }

  // Index of keypoint `name`; throws Error naming it and the file.
  int KeypointIndex(const std::string& name) const;
  // The first keypoint that tracks SMPL-X joint `human_joint`, or -1 (e.g. the robot point
  // standing for the human wrist, whatever the robot calls it).
  int KeypointTracking(int human_joint) const {
    for (size_t k = 0; k < keypoints_.size(); ++k) {
      if (keypoints_[k].human_joint == human_joint) return static_cast<int>(k);
    }
    return -1;
  }
  // `names` as keypoint indices (Error naming an unknown one), where the name `human_wrists`
  // (unless a keypoint is called so) stands for the keypoints tracking the human's left and
  // right wrists, those the map has, whatever the robot calls them.
  std::vector<int> ResolveKeypoints(const std::vector<std::string>& names) const;
  // The weights of every keypoint for `stage`; throws Error when the file has no such stage.
  std::vector<KeypointWeights> Weights(const std::string& stage) const;

 private:
  std::filesystem::path path_;
  std::string robot_name_;
  std::vector<std::string> stages_;
  std::vector<Keypoint> keypoints_;
  std::vector<KeypointChain> chains_;
  std::optional<double> root_scale_;
  MetricPointSets metrics_;
  int root_ = 0;
  Eigen::VectorXd calibration_q_;
  Eigen::Matrix3d R_JR_ = Eigen::Matrix3d::Identity();
};

}  // namespace ikeer::retarget
