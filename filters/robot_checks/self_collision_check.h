// Self-collision: the deepest interpenetrating pair of the robot's capsules (robot.yaml's
// `collision` file; retarget/collision_model.h) on every frame.
//   figures: self_collision_depth_max_m (NaN without capsules), self_collision_frames (frames
//            deeper than self_collision_depth_m)
//   drop:    self_collision, when more than self_collision_max_frames frames are that deep
//            (ProtoMotions: any), at those frames
#pragma once

#include <memory>

#include "curation/core/params.h"
#include "filters/robot_checks/robot_check.h"
#include "retarget/collision_model.h"

namespace ikeer::filters {

class SelfCollisionCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  // Loads the robot's capsules; Error when robot.yaml has no `collision` file.
  SelfCollisionCheck(const curation::Params& p, const retarget::RobotDescription& robot);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double depth_m_;
  const int64_t max_frames_;
  std::unique_ptr<retarget::CollisionModel> collision_;
};

}  // namespace ikeer::filters
