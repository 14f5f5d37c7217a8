// Reachability (IK-EER Fig. 2's idea): the scaled human targets of the reach keypoints (by
// default those tracking the wrists), in the root frame, must fall in the robot's reachable
// workspace: one octree map per keypoint, sampled from joint space and cached on disk
// (filters/reachability_map.h).
//   figures: unreachable_frac (frames with any target out of reach), unreachable_frac_<keypoint>
//   drop:    unreachable, when unreachable_frac > max_unreachable_fraction, at those frames
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "curation/core/job_resources.h"
#include "curation/core/params.h"
#include "filters/reachability_map.h"
#include "filters/robot_checks/robot_check.h"

namespace ikeer::filters {

class ReachCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  // Builds (or loads from r.cache_dir) the maps of the reach keypoints of the job's keypoint map.
  ReachCheck(const curation::Params& p, const curation::JobResources& r);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double max_unreachable_;
  std::vector<int> keypoints_;      // keypoint-map indices
  std::vector<std::string> names_;  // their names, for the figures
  std::shared_ptr<const ReachabilityMaps> maps_;
};

}  // namespace ikeer::filters
