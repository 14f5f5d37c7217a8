#include "filters/robot_checks/self_collision_check.h"

#include <limits>
#include <string>
#include <vector>

#include "curation/core/frame_ranges.h"
#include "io/error.h"
#include "io/format_fixed.h"

namespace ikeer::filters {

using io::FormatFixed;

void SelfCollisionCheck::Declare(curation::ParamDecls* d) {
  d->Double("self_collision_depth_m", 0.05, 0.0, 1.0,
            "capsule penetration deeper than this is a self-collision (ProtoMotions 5 cm)")
      .Int("self_collision_max_frames", 0, 0, 1000000,
           "drop when more frames than this self-collide (ProtoMotions: any)");
}

SelfCollisionCheck::SelfCollisionCheck(const curation::Params& p,
                                       const retarget::RobotDescription& robot)
    : depth_m_(p.GetDouble("self_collision_depth_m")),
      max_frames_(p.GetInt("self_collision_max_frames")) {
  if (robot.collision_path.empty()) {
    throw Error("robot_attributes: robot description " + robot.yaml_path.string() +
                " has no `collision` file (self-collision capsules)");
  }
  collision_ = std::make_unique<retarget::CollisionModel>(
      retarget::CollisionModel::Load(robot.collision_path, robot.model));
}

std::optional<CheckDrop> SelfCollisionCheck::Run(const RobotCheckInput& in,
                                                 curation::Metrics* m) const {
  const int T = in.frames();
  std::vector<bool> bad(static_cast<size_t>(T), false);
  double depth_max = -std::numeric_limits<double>::infinity();
  int depth_frame = -1, frames = 0;
  retarget::SelfContact deepest;
  for (int t = 0; t < T; ++t) {
    const retarget::SelfContact c = collision_->Deepest(in.fk.frame(t));
    if (c.depth_m > depth_m_) {
      bad[t] = true;
      ++frames;
    }
    if (c.depth_m > depth_max) depth_max = c.depth_m, depth_frame = t, deepest = c;
  }
  (*m)["self_collision_depth_max_m"] = T > 0 && collision_->num_capsules() > 0
                                           ? depth_max
                                           : std::numeric_limits<double>::quiet_NaN();
  (*m)["self_collision_frames"] = frames;
  if (!(frames > max_frames_)) return std::nullopt;
  return CheckDrop{"self_collision",
                   collision_->capsule(deepest.capsule_a).link + " and " +
                       collision_->capsule(deepest.capsule_b).link + " interpenetrate by " +
                       FormatFixed(depth_max) + " m at frame " + std::to_string(depth_frame) +
                       "; " + std::to_string(frames) + " frames deeper than " +
                       FormatFixed(depth_m_) +
                       " m (> self_collision_max_frames = " + std::to_string(max_frames_) + ")",
                   curation::RangesOf(bad)};
}

}  // namespace ikeer::filters
