// `ikeer bench`'s unit of cost: one robot forward-kinematics pass plus the position Jacobians of
// every keypoint of the job's map — the inner step of every IK and refinement evaluation.
//
// Frames per second move with the machine (2x between two runs of the same commit on a shared
// VM); a stage's CPU time per frame divided by this unit's CPU time, both measured in the same
// run, does not: it says how many FK + Jacobian evaluations a frame costs, which compares across
// machines, loads and commits.
#pragma once

#include <cstdint>

#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"

namespace ikeer::bench {

struct CostUnit {
  int64_t evaluations = 0;
  double cpu_s = 0.0;  // thread CPU time of all evaluations
  int keypoints = 0;   // Jacobians per evaluation
  double seconds() const { return evaluations > 0 ? cpu_s / static_cast<double>(evaluations) : 0; }
  // How many units `cpu_s_per_frame` is (0 when unmeasured).
  double Units(double cpu_s_per_frame) const {
    return seconds() > 0 ? cpu_s_per_frame / seconds() : 0.0;
  }
};

// Times FK + every keypoint's BodyPointJacobian on `evaluations` configurations drawn uniformly
// inside the joint limits (seeded: the same configurations every run).
CostUnit MeasureCostUnit(const retarget::RobotDescription& robot, const retarget::KeypointMap& map,
                         int64_t evaluations = 20000, uint64_t seed = 7);

}  // namespace ikeer::bench
