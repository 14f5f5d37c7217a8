// Skating: the mean horizontal speed of the feet's toe and heel points while they are on the
// ground (below skating_height_m; PHUMA's definition, retarget/metrics/motion_metrics.h).
//   figures: skating_mps (NaN when no foot point ever touches the ground)
//   drop:    skating, when skating_mps > max_skating_mps (the whole motion)
#pragma once

#include <vector>

#include "curation/core/params.h"
#include "filters/robot_checks/robot_check.h"

namespace ikeer::filters {

class SkatingCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  SkatingCheck(const curation::Params& p, const retarget::RobotDescription& robot);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double max_skating_, height_m_;
  std::vector<int> foot_points_;  // toe and heel of every robot.yaml foot
};

}  // namespace ikeer::filters
