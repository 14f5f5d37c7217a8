#include "filters/robot_checks/joint_velocity_check.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "curation/core/frame_ranges.h"
#include "io/format_fixed.h"

namespace ikeer::filters {

using io::FormatFixed;

void JointVelocityCheck::Declare(curation::ParamDecls* d) {
  d->Double("velocity_limit_scale", 1.0, 0.01, 100.0,
            "joint speed limit = this x the URDF velocity limit (G1: 20-37 rad/s; "
            "ProtoMotions caps any DoF at 40 rad/s)")
      .Double("max_velocity_frame_fraction", 0.0, 0.0, 1.0,
              "drop when more than this fraction of frames exceed a speed limit (0 = any frame, "
              "as ProtoMotions)");
}

JointVelocityCheck::JointVelocityCheck(const curation::Params& p)
    : limit_scale_(p.GetDouble("velocity_limit_scale")),
      max_fraction_(p.GetDouble("max_velocity_frame_fraction")) {}

std::optional<CheckDrop> JointVelocityCheck::Run(const RobotCheckInput& in,
                                                 curation::Metrics* m) const {
  const retarget::RobotModel& model = in.robot.model;
  const Eigen::MatrixXd& q = in.traj.q;
  const int T = in.frames();
  const int N = model.num_q();
  const double fps = in.traj.fps;
  const Eigen::VectorXd vmax = model.velocity_limits() * limit_scale_;

  std::vector<bool> bad(static_cast<size_t>(T), false);
  double max_ratio = 0.0, max_speed = 0.0;
  int ratio_joint = -1, ratio_frame = -1, over_frames = 0;
  for (int t = 1; t < T; ++t) {
    for (int j = 0; j < N; ++j) {
      const double speed = std::abs(q(t, j) - q(t - 1, j)) * fps;
      max_speed = std::max(max_speed, speed);
      const double ratio = std::isfinite(vmax(j)) && vmax(j) > 0 ? speed / vmax(j) : 0.0;
      if (ratio > max_ratio) max_ratio = ratio, ratio_joint = j, ratio_frame = t;
      if (ratio > 1.0) bad[t] = true;
    }
    over_frames += bad[t] ? 1 : 0;
  }
  const double over_frac = T > 1 ? static_cast<double>(over_frames) / (T - 1) : 0.0;
  (*m)["joint_velocity_max_ratio"] = max_ratio;
  (*m)["joint_velocity_max_radps"] = max_speed;
  (*m)["joint_velocity_over_frac"] = over_frac;
  if (!(over_frames > 0 && over_frac > max_fraction_)) return std::nullopt;
  return CheckDrop{"joint_velocity",
                   model.joint(ratio_joint).name + " moves at " + FormatFixed(max_ratio, 2) +
                       " x " + FormatFixed(limit_scale_, 2) + " x its URDF velocity limit (" +
                       FormatFixed(model.joint(ratio_joint).velocity, 1) + " rad/s) at frame " +
                       std::to_string(ratio_frame) + "; " + std::to_string(over_frames) +
                       " frames over (fraction " + FormatFixed(over_frac, 4) +
                       " > max_velocity_frame_fraction = " + FormatFixed(max_fraction_, 4) + ")",
                   curation::RangesOf(bad)};
}

}  // namespace ikeer::filters
