#include "filters/robot_checks/balance_check.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "curation/core/frame_ranges.h"
#include "filters/balance.h"
#include "io/format_fixed.h"
#include "retarget/metrics/motion_metrics.h"

namespace ikeer::filters {

using io::FormatFixed;

void BalanceCheck::Declare(curation::ParamDecls* d) {
  d->Double("contact_height_m", retarget::kSkatingHeightThreshold, 1e-5, 0.5,
            "balance: besides the feet the retargeting put in contact, a foot bears weight "
            "when its lowest sole contact point is below this height (m; PHUMA's robot-foot "
            "contact band, 2.5 mm)")
      .String("balance_model", "zmp",
              "zmp: the zero-moment point of the whole-body dynamics (CoM acceleration, "
              "centroidal angular momentum rate) must stay in the support polygon of the feet "
              "in contact (labelled or on the floor); static: the CoM ground projection must",
              {"zmp", "static"})
      .Double("balance_margin_m", 0.1, 0.0, 10.0,
              "the ZMP (static: the CoM projection) farther than this outside the support "
              "polygon is off balance (KungfuBot: CoM-CoP distance 0.1 m)")
      .Double("balance_min_s", 2.0, 0.0, 3600.0,
              "drop when off balance this long in a row (KungfuBot: 100 frames at 50 fps)");
}

BalanceCheck::BalanceCheck(const curation::Params& p)
    : contact_height_(p.GetDouble("contact_height_m")),
      margin_m_(p.GetDouble("balance_margin_m")),
      min_s_(p.GetDouble("balance_min_s")),
      zmp_(p.GetString("balance_model") == "zmp") {}

std::optional<CheckDrop> BalanceCheck::Run(const RobotCheckInput& in, curation::Metrics* m) const {
  const int T = in.frames();
  const double fps = in.traj.fps;
  // Support feet from the contact labels and the floor.
  const BalanceTrace balance = MeasureBalance(in.robot, in.traj, in.fk, contact_height_);
  const std::vector<double>& outside = zmp_ ? balance.zmp_outside : balance.com_outside;
  const double com_max = balance.com_outside_max(), zmp_max = balance.zmp_outside_max();
  std::vector<bool> off_balance(static_cast<size_t>(T), false);
  for (int t = 0; t < T; ++t) off_balance[t] = outside[t] > margin_m_;  // NaN: false
  int longest = 0;
  for (const curation::FrameRange& run : curation::RangesOf(off_balance)) {
    longest = std::max(longest, run.size());
  }
  (*m)["balance_support_frac"] = T > 0 ? static_cast<double>(balance.support_frames) / T : 0.0;
  (*m)["zmp_unloaded_frac"] = T > 0 ? static_cast<double>(balance.unloaded_frames) / T : 0.0;
  (*m)["com_outside_max_m"] = com_max;
  (*m)["zmp_margin_max_m"] = zmp_max;
  (*m)["balance_outside_max_s"] = longest / fps;

  // Runs off balance of at least balance_min_s.
  const int min_run = std::max(1, static_cast<int>(std::ceil(min_s_ * fps - 1e-9)));
  std::vector<curation::FrameRange> unbalanced;
  for (const curation::FrameRange& r : curation::RangesOf(off_balance)) {
    if (r.size() >= min_run) unbalanced.push_back(r);
  }
  if (unbalanced.empty()) return std::nullopt;
  return CheckDrop{std::string("balance"),
                   std::string(zmp_ ? "the zero-moment point" : "the centre of mass") +
                       " is up to " + FormatFixed(zmp_ ? zmp_max : com_max) +
                       " m outside the support polygon; beyond balance_margin_m = " +
                       FormatFixed(margin_m_) + " for " + FormatFixed(longest / fps, 2) +
                       " s in a row from frame " + std::to_string(unbalanced.front().begin) +
                       " (>= balance_min_s = " + FormatFixed(min_s_, 2) + ")",
                   unbalanced};
}

}  // namespace ikeer::filters
