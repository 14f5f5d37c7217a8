// The point sets the retargeting metrics are defined over (metrics.md), declared per robot in
// its keypoint map's `metrics:` section (configs/keypoint_maps/*.yaml) rather than in code, so
// that a robot with fewer or more limbs is configuration only, and so that retarget_metrics'
// per-sequence numbers, robot_attributes' thresholds, ikeer_refine's energy envelope and
// `ikeer eval`'s table measure the same points:
//
//   metrics:
//     g_mpjpe: [<keypoint>, ...]   # G_MPJPE: these keypoints' tracked points vs their targets
//     jerk:    [<keypoint>, ...]   # jerk of these keypoints' tracked points (hands, feet)
//     energy:  [<keypoint>, ...]   # the upper-body motion signal m(t) (upper_body_energy.h)
//     align:                       # Align (BEAT2 BC) and L1 diversity, pelvis-relative:
//       - {keypoint: <keypoint>,   #   its human joint is the one this point stands for
//          link: <URDF link or robot.yaml point>,   # the point measured
//          scale: root | <chain>}  #   whose scale multiplies that joint's BEAT2 mean speed
//
// Every list must be non-empty and name keypoints of the map, each at most once. KeypointMap::
// Load parses and validates the section once (a problem is an Error "keypoint map <file>:
// metrics.<key>: ..."); a job's stages read it from the job's RetargetSetup:
//
//   const MetricPointSets& sets = resources.retarget->metrics();   // = map.metrics()
//   for (int k : sets.g_mpjpe) map.keypoint(k) ...
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ikeer::retarget {

class KeypointMap;
struct RobotDescription;

// One entry of metrics.align.
struct AlignPoint {
  int keypoint = -1;     // index in the map
  int human_joint = -1;  // SMPL-X joint (the keypoint's)
  std::string link;      // as written: a URDF link or a robot.yaml point
  int body = 0;          // the point, resolved on the robot model
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();
  std::string chain;  // the scale's chain; empty = the root scale
};

struct MetricPointSets {
  std::vector<int> g_mpjpe;  // keypoint indices, in the declared order
  std::vector<int> jerk;
  std::vector<int> energy;
  std::vector<AlignPoint> align;
};

// Parses `metrics_node` (the map file's `metrics:` value) against `map` and `robot`. Throws
// Error naming the map file and the key.
MetricPointSets ParseMetricPointSets(const YAML::Node& metrics_node, const KeypointMap& map,
                                     const RobotDescription& robot);

}  // namespace ikeer::retarget
