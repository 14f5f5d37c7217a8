// `ikeer bench`'s peer: orocos-KDL's position IK (ChainIkSolverPos_LMA, default settings) on the
// robot's four limb chains, solving the same per-frame keypoint targets as `ik_init`, so the
// bench can put ik_init's speed next to a widely used IK solver's — and say how well each
// reaches its targets.
//
//   KdlLimbPeer peer(robot, map);                    // chains built from the RobotModel
//   KdlPeerStats s = peer.Solve(targets, ik_init_trajectory);
//   s.fps();  s.pos_err_mean_m();  s.ik_init_pos_err_mean_m();
//
// The limbs are the keypoints on the SMPL-X ankles and wrists (the feet's and hands' poses).
// Each chain runs from the limb's base — the nearest ancestor body where the tree branches: the
// pelvis for the legs, the torso for the arms — to the keypoint's body, with a fixed tip segment
// at the tracked point oriented like the keypoint's rotation link. Segments come straight from
// the RobotModel's bodies (joint frame X_PJ, axis), as kdl_parser would build them from the URDF.
//
// The comparison, kept simple and fair: per frame, the chain base's world pose is the robot's
// own at ik_init's solution (root pose and waist), and each chain's goal is the keypoint's
// target pose (position of the point, orientation of the rotation link) expressed in that base.
// Every chain is warm-started from its previous frame's solution, the first frame from the zero
// pose clamped into the limits (ik_init's cold start). Only the CartToJnt calls are timed. KDL
// knows no joint limits; the stats count solutions outside them. Errors are measured with the
// project's FK (the KDL solution written into ik_init's q), which also checks the chains.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::bench {

struct KdlLimbInfo {
  std::string keypoint;   // keypoint name in the map, e.g. "left_wrist"
  std::string base_link;  // chain base, e.g. "torso_link"
  std::string tip_link;   // the keypoint's body, e.g. "left_wrist_yaw_link"
  int joints = 0;
};

struct KdlPeerStats {
  int64_t frames = 0;         // frames solved (all limbs of a frame)
  int64_t solves = 0;         // CartToJnt calls (frames x limbs)
  double wall_s = 0.0;        // steady_clock over the CartToJnt calls
  double cpu_s = 0.0;         // thread CPU time over the same
  int64_t failures = 0;       // CartToJnt returned an error (max iterations, small gradient, ...)
  int64_t iterations = 0;     // LMA iterations, summed
  int64_t out_of_limits = 0;  // solutions with a joint outside the URDF limits
  // Errors at the limb keypoints (project FK): KDL's solutions, and ik_init's on the same ones.
  double pos_err_sum_m = 0.0, pos_err_max_m = 0.0;
  double rot_err_sum_rad = 0.0, rot_err_max_rad = 0.0;
  double ik_init_pos_err_sum_m = 0.0, ik_init_rot_err_sum_rad = 0.0;

  double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0; }
  double fps_cpu() const { return cpu_s > 0 ? static_cast<double>(frames) / cpu_s : 0.0; }
  double pos_err_mean_m() const { return Mean(pos_err_sum_m); }
  double rot_err_mean_rad() const { return Mean(rot_err_sum_rad); }
  double ik_init_pos_err_mean_m() const { return Mean(ik_init_pos_err_sum_m); }
  double ik_init_rot_err_mean_rad() const { return Mean(ik_init_rot_err_sum_rad); }
  double iterations_mean() const { return Mean(static_cast<double>(iterations)); }
  void Add(const KdlPeerStats& other);

 private:
  double Mean(double sum) const { return solves > 0 ? sum / static_cast<double>(solves) : 0.0; }
};

class KdlLimbPeer {
 public:
  // `robot` and `map` must outlive the peer. Throws Error naming the map when it has no
  // keypoint on one of the four SMPL-X joints, or a keypoint whose rotation link is not on the
  // body of its point.
  KdlLimbPeer(const retarget::RobotDescription& robot, const retarget::KeypointMap& map);
  ~KdlLimbPeer();
  KdlLimbPeer(const KdlLimbPeer&) = delete;
  KdlLimbPeer& operator=(const KdlLimbPeer&) = delete;

  std::vector<KdlLimbInfo> limbs() const;

  // Solves every frame of `targets`; `base` is ik_init's trajectory of the same frames.
  // Throws Error when the frame counts differ.
  KdlPeerStats Solve(const retarget::RetargetTargets& targets,
                     const retarget::RobotTrajectory& base);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ikeer::bench
