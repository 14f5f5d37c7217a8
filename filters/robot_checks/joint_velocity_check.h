// Joint speed: backward differences of q against the URDF velocity limits (times a scale).
//   figures: joint_velocity_max_ratio (speed / limit), joint_velocity_max_radps,
//            joint_velocity_over_frac (frames with a joint over its limit, of T − 1 steps)
//   drop:    joint_velocity, when more than max_velocity_frame_fraction of the steps are over
//            (0: any, as ProtoMotions), at those frames (frame t holds the step from t − 1)
#pragma once

#include "curation/core/params.h"
#include "filters/robot_checks/robot_check.h"

namespace ikeer::filters {

class JointVelocityCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  explicit JointVelocityCheck(const curation::Params& p);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double limit_scale_, max_fraction_;
};

}  // namespace ikeer::filters
