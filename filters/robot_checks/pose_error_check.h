// Pose error: G_MPJPE of the keypoint map's `metrics.g_mpjpe` keypoints (PHUMA's 12 on the G1)
// against the targets the trajectory was solved for: a retargeting that failed to follow the
// human.
//   figures: g_mpjpe_m (the same function retarget_metrics reports; trajectory_points.h)
//   drop:    pose_error, when g_mpjpe_m > max_g_mpjpe_m (the whole motion)
#pragma once

#include <memory>
#include <vector>

#include "curation/core/job_resources.h"
#include "curation/core/params.h"
#include "filters/robot_checks/robot_check.h"
#include "retarget/retarget_setup.h"

namespace ikeer::filters {

class PoseErrorCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  PoseErrorCheck(const curation::Params& p, const curation::JobResources& r);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double max_g_mpjpe_;
  std::shared_ptr<const retarget::RetargetSetup> setup_;  // its map and metric point sets
};

}  // namespace ikeer::filters
