#include "filters/robot_checks/pose_error_check.h"

#include "io/format_fixed.h"
#include "retarget/metrics/trajectory_points.h"

namespace ikeer::filters {

using io::FormatFixed;

void PoseErrorCheck::Declare(curation::ParamDecls* d) {
  d->Double("max_g_mpjpe_m", 0.15, 0.0, 10.0,
            "drop when G_MPJPE (PHUMA's 12 keypoints) exceeds this (m); the IK-EER paper's "
            "corpus means are 0.04-0.05 for working retargeters, 0.7-0.9 for failing ones");
}

PoseErrorCheck::PoseErrorCheck(const curation::Params& p, const curation::JobResources& r)
    : max_g_mpjpe_(p.GetDouble("max_g_mpjpe_m")), setup_(r.retarget) {}

std::optional<CheckDrop> PoseErrorCheck::Run(const RobotCheckInput& in,
                                             curation::Metrics* m) const {
  const double g_mpjpe =
      retarget::TrajectoryGlobalMpjpe(in.fk, setup_->map, setup_->metrics().g_mpjpe, in.targets);
  (*m)["g_mpjpe_m"] = g_mpjpe;
  if (!(g_mpjpe > max_g_mpjpe_)) return std::nullopt;
  return CheckDrop{"pose_error",
                   "G_MPJPE " + FormatFixed(g_mpjpe) + " m over PHUMA's 12 keypoints (> " +
                       "max_g_mpjpe_m = " + FormatFixed(max_g_mpjpe_) + ")",
                   {}};
}

}  // namespace ikeer::filters
