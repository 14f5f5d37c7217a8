// Balance (filters/balance.h): the zero-moment point of the whole-body dynamics (or, with
// balance_model: static, the CoM's ground projection) against the support polygon of the feet
// in contact, per frame.
//   figures: balance_support_frac, zmp_unloaded_frac, com_outside_max_m, zmp_margin_max_m,
//            balance_outside_max_s (the longest run beyond balance_margin_m)
//   drop:    balance, when the point stays beyond balance_margin_m for balance_min_s in a row
//            (KungfuBot: CoM-CoP 0.1 m for 100 frames at 50 fps), at those runs
#pragma once

#include "curation/core/params.h"
#include "filters/robot_checks/robot_check.h"

namespace ikeer::filters {

class BalanceCheck : public RobotCheck {
 public:
  static void Declare(curation::ParamDecls* d);
  explicit BalanceCheck(const curation::Params& p);
  std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;

 private:
  const double contact_height_, margin_m_, min_s_;
  const bool zmp_;  // balance_model: zmp (else static: the CoM projection)
};

}  // namespace ikeer::filters
