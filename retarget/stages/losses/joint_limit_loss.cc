// Loss `joint_limits`: a soft margin inside the URDF position limits (the limits themselves
// are hard parameter bounds of the problem). With range r_j = upper_j − lower_j and margin m
// (a fraction of the range, PHUMA uses 2 %), per frame and joint
//   r = max(0, q_j − (upper_j − m r_j)) + max(0, (lower_j + m r_j) − q_j)   (rad),
// so poses keep away from the mechanical stops without a hard wall. Continuous joints (no
// limits) give 0.
#include <cmath>

#include "retarget/stages/losses/builtin_losses.h"

namespace ikeer::retarget {
namespace {

// One span of joints at one frame; lo / hi per coordinate of the span.
class LimitMarginCost final : public ceres::CostFunction {
 public:
  LimitMarginCost(Eigen::VectorXd lo, Eigen::VectorXd hi, double sqrt_weight)
      : lo_(std::move(lo)), hi_(std::move(hi)), s_(sqrt_weight) {
    set_num_residuals(static_cast<int>(lo_.size()));
    mutable_parameter_block_sizes()->push_back(num_residuals());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(lo_.size());
    double* J = jacobians != nullptr ? jacobians[0] : nullptr;
    if (J != nullptr) std::fill(J, J + n * n, 0.0);
    for (int j = 0; j < n; ++j) {
      const double q = x[0][j];
      double r = 0.0, d = 0.0;
      if (q > hi_[j]) {
        r = q - hi_[j];
        d = 1.0;
      } else if (q < lo_[j]) {
        r = lo_[j] - q;
        d = -1.0;
      }
      residuals[j] = s_ * r;
      if (J != nullptr) J[j * n + j] = s_ * d;
    }
    return true;
  }

 private:
  const Eigen::VectorXd lo_, hi_;  // the soft band's edges (±inf for continuous joints)
  const double s_;
};

class JointLimitLoss : public Loss {
 public:
  explicit JointLimitLoss(const curation::Params& p) : margin_(p.GetDouble("margin")) {}
  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0) return;
    const Eigen::VectorXd lower = ctx.model->lower_limits();
    const Eigen::VectorXd upper = ctx.model->upper_limits();
    Eigen::VectorXd lo = lower, hi = upper;
    for (int j = 0; j < lower.size(); ++j) {
      if (!std::isfinite(lower[j]) || !std::isfinite(upper[j])) continue;
      const double m = margin_ * (upper[j] - lower[j]);
      lo[j] = lower[j] + m;
      hi[j] = upper[j] - m;
    }
    for (int sp = 0; sp < ctx.layout->num_spans(); ++sp) {
      const FrameSpan& span = ctx.layout->span(sp);
      if (span.offset < kRootColumns) continue;  // the root translation has no limits
      const int j0 = span.offset - kRootColumns;
      for (int i = 0; i < ctx.frames(); ++i) {
        ctx.AddOnSpans(new LimitMarginCost(lo.segment(j0, span.size), hi.segment(j0, span.size),
                                           std::sqrt(weight)),
                       {ctx.Span(i, sp)});
      }
    }
  }

 private:
  const double margin_;
};

}  // namespace

LossInfo JointLimitLossInfo() {
  curation::ParamDecls d;
  d.Double("margin", 0.02, 0.0, 0.49,
           "soft band inside each URDF joint range, as a fraction of the range");
  return {"joint_limits",
          "hinge on joint angles inside a margin of the URDF limits (rad^2); the limits are hard",
          std::move(d),
          [](const curation::Params& p) { return std::make_unique<JointLimitLoss>(p); }};
}

}  // namespace ikeer::retarget
