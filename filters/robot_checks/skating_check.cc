#include "filters/robot_checks/skating_check.h"

#include <cmath>

#include "io/format_fixed.h"
#include "retarget/metrics/motion_metrics.h"
#include "retarget/metrics/trajectory_points.h"

namespace ikeer::filters {

using io::FormatFixed;

void SkatingCheck::Declare(curation::ParamDecls* d) {
  d->Double("max_skating_mps", 0.2, 0.0, 100.0,
            "drop when the skating velocity exceeds this (m/s); the IK-EER paper reports "
            "0.063 (IK-EER) to 0.19 (GMR) corpus means")
      .Double("skating_height_m", retarget::kSkatingHeightThreshold, 1e-5, 0.1,
              "a foot point is on the ground below this height for skating (PHUMA: 2.5 mm)");
}

SkatingCheck::SkatingCheck(const curation::Params& p, const retarget::RobotDescription& robot)
    : max_skating_(p.GetDouble("max_skating_mps")), height_m_(p.GetDouble("skating_height_m")) {
  for (const retarget::FootDescription& foot : robot.feet) {
    foot_points_.push_back(foot.toe);
    foot_points_.push_back(foot.heel);
  }
}

std::optional<CheckDrop> SkatingCheck::Run(const RobotCheckInput& in, curation::Metrics* m) const {
  const double skating = retarget::SkatingVelocity(retarget::NamedPointTracks(in.fk, foot_points_),
                                                   in.traj.fps, 0.0, height_m_);
  (*m)["skating_mps"] = skating;
  if (std::isnan(skating) || !(skating > max_skating_)) return std::nullopt;
  return CheckDrop{"skating",
                   "the feet slide at " + FormatFixed(skating) + " m/s while on the ground (> " +
                       "max_skating_mps = " + FormatFixed(max_skating_) + ")",
                   {}};
}

}  // namespace ikeer::filters
