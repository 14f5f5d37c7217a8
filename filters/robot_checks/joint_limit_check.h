// Joint position limits: a joint beyond its URDF limits by more than a tolerance (ProtoMotions
// and PHUMA count any violation; the tolerance absorbs the refinement's soft-penalty overshoot).
//   figures: joint_violation_max_rad, joint_violation_frames (retarget::JointLimitViolation)
//   drop:    joint_limits, at the frames with a joint beyond tolerance
#pragma once

#include "curation/core/job_resources.h"
#include "curation/core/params.h"
#include "filters/robot_checks/robot_check.h"

namespace ikeer::filters {

class JointLimitCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  explicit JointLimitCheck(const curation::Params& p);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double tolerance_rad_;
};

}  // namespace ikeer::filters
