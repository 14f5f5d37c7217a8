#include "filters/robot_checks/joint_limit_check.h"

#include <algorithm>
#include <string>
#include <vector>

#include "curation/core/frame_ranges.h"
#include "io/format_fixed.h"
#include "retarget/metrics/motion_metrics.h"

namespace ikeer::filters {

using io::FormatFixed;

void JointLimitCheck::Declare(curation::ParamDecls* d) {
  d->Double("joint_limit_tolerance_rad", 0.01, 0.0, 3.2,
            "allowed overshoot of the URDF position limits (rad); ProtoMotions and PHUMA count "
            "any violation, this absorbs the refinement's soft-penalty overshoot");
}

JointLimitCheck::JointLimitCheck(const curation::Params& p)
    : tolerance_rad_(p.GetDouble("joint_limit_tolerance_rad")) {}

std::optional<CheckDrop> JointLimitCheck::Run(const RobotCheckInput& in,
                                              curation::Metrics* m) const {
  const retarget::RobotModel& model = in.robot.model;
  const Eigen::MatrixXd& q = in.traj.q;
  const int T = in.frames();
  const int N = model.num_q();
  const Eigen::VectorXd lower = model.lower_limits(), upper = model.upper_limits();

  // JointLimitViolation for the summary, per frame for the bad frames.
  const retarget::JointViolation violation = retarget::JointLimitViolation(q, lower, upper);
  (*m)["joint_violation_max_rad"] = violation.max_rad;
  (*m)["joint_violation_frames"] = violation.frame_fraction;
  std::vector<bool> bad(static_cast<size_t>(T), false);
  // A float rounding at a limit (5.6e-17 rad) is never a violation, even at tolerance 0.
  const double tolerance = std::max(tolerance_rad_, retarget::kJointViolationTolerance);
  double worst = 0.0;
  int worst_frame = -1, worst_joint = -1;
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < N; ++j) {
      const double v = std::max({0.0, lower(j) - q(t, j), q(t, j) - upper(j)});
      if (v > tolerance) bad[t] = true;
      if (v > worst) worst = v, worst_frame = t, worst_joint = j;
    }
  }
  if (!(worst > tolerance)) return std::nullopt;
  return CheckDrop{"joint_limits",
                   model.joint(worst_joint).name + " is " + FormatFixed(worst, 4) +
                       " rad beyond its URDF limits [" + FormatFixed(lower(worst_joint), 4) + ", " +
                       FormatFixed(upper(worst_joint), 4) + "] at frame " +
                       std::to_string(worst_frame) +
                       " (> joint_limit_tolerance_rad = " + FormatFixed(tolerance_rad_, 4) + ")",
                   curation::RangesOf(bad)};
}

}  // namespace ikeer::filters
