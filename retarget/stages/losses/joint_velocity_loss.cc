// Loss `joint_velocity`: joint speeds beyond the URDF velocity limits, per consecutive frame
// pair and joint
//   r = max(0, |q_j(t+1) − q_j(t)| · fps − scale · v_j)      (rad/s),
// v_j the URDF <limit velocity>; joints without one (infinite) give 0.
#include <cmath>

#include "retarget/stages/losses/builtin_losses.h"

namespace ikeer::retarget {
namespace {

// One span of joints between two consecutive frames; vmax per coordinate of the span.
class VelocityCost final : public ceres::CostFunction {
 public:
  VelocityCost(Eigen::VectorXd vmax, double fps, double sqrt_weight)
      : vmax_(std::move(vmax)), fps_(fps), s_(sqrt_weight) {
    set_num_residuals(static_cast<int>(vmax_.size()));
    for (int b = 0; b < 2; ++b) mutable_parameter_block_sizes()->push_back(num_residuals());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(vmax_.size());
    for (int b = 0; b < 2; ++b) {
      if (jacobians != nullptr && jacobians[b] != nullptr) {
        std::fill(jacobians[b], jacobians[b] + n * n, 0.0);
      }
    }
    for (int j = 0; j < n; ++j) {
      const double v = (x[1][j] - x[0][j]) * fps_;
      const double excess = std::abs(v) - vmax_[j];
      if (!(excess > 0.0)) {
        residuals[j] = 0.0;
        continue;
      }
      residuals[j] = s_ * excess;
      const double d = s_ * fps_ * (v > 0.0 ? 1.0 : -1.0);
      if (jacobians != nullptr) {
        if (jacobians[0] != nullptr) jacobians[0][j * n + j] = -d;
        if (jacobians[1] != nullptr) jacobians[1][j * n + j] = d;
      }
    }
    return true;
  }

 private:
  const Eigen::VectorXd vmax_;
  const double fps_;
  const double s_;
};

class JointVelocityLoss : public Loss {
 public:
  explicit JointVelocityLoss(const curation::Params& p) : scale_(p.GetDouble("scale")) {}
  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0) return;
    const Eigen::VectorXd vmax = scale_ * ctx.model->velocity_limits();
    for (int sp = 0; sp < ctx.layout->num_spans(); ++sp) {
      const FrameSpan& span = ctx.layout->span(sp);
      if (span.offset < kRootColumns) continue;  // the root translation has no URDF limit
      const Eigen::VectorXd v = vmax.segment(span.offset - kRootColumns, span.size);
      for (int i = 0; i + 1 < ctx.frames(); ++i) {
        ctx.AddOnSpans(new VelocityCost(v, ctx.fps, std::sqrt(weight)),
                       {ctx.Span(i, sp), ctx.Span(i + 1, sp)});
      }
    }
  }

 private:
  const double scale_;
};

}  // namespace

LossInfo JointVelocityLossInfo() {
  curation::ParamDecls d;
  d.Double("scale", 1.0, 0.01, 10.0, "fraction of the URDF velocity limit that is allowed");
  return {"joint_velocity", "hinge on joint speeds beyond the URDF velocity limits ((rad/s)^2)",
          std::move(d),
          [](const curation::Params& p) { return std::make_unique<JointVelocityLoss>(p); }};
}

}  // namespace ikeer::retarget
