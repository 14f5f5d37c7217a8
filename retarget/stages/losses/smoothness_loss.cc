// Loss `smoothness`: accelerations by second differences, per interior frame
//   r_t = [ s_root · a_root(t) ; a_q(t) ],   a(t) = (x_{t+1} − 2 x_t + x_{t−1}) · fps²,
// so the cost is Σ_t s_root² ‖p̈_WR‖² + ‖q̈‖² in (m/s²)² and (rad/s²)². Linear: constant
// Jacobian blocks (fps² · {1, −2, 1}).
#include <cmath>

#include "retarget/stages/losses/builtin_losses.h"

namespace ikeer::retarget {
namespace {

// One span's accelerations at one frame; `scale` per coordinate (√w · fps² · root scale).
class AccelerationCost final : public ceres::CostFunction {
 public:
  explicit AccelerationCost(std::vector<double> scale)
      : n_(static_cast<int>(scale.size())), scale_(std::move(scale)) {
    set_num_residuals(n_);
    for (int b = 0; b < 3; ++b) mutable_parameter_block_sizes()->push_back(n_);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    static constexpr double kCoeff[3] = {1.0, -2.0, 1.0};
    for (int k = 0; k < n_; ++k) residuals[k] = scale_[k] * (x[0][k] - 2.0 * x[1][k] + x[2][k]);
    if (jacobians == nullptr) return true;
    for (int b = 0; b < 3; ++b) {
      if (jacobians[b] == nullptr) continue;
      std::fill(jacobians[b], jacobians[b] + n_ * n_, 0.0);
      for (int k = 0; k < n_; ++k) jacobians[b][k * n_ + k] = kCoeff[b] * scale_[k];
    }
    return true;
  }

 private:
  const int n_;
  const std::vector<double> scale_;
};

class SmoothnessLoss : public Loss {
 public:
  explicit SmoothnessLoss(const curation::Params& p) : root_scale_(p.GetDouble("root_scale")) {}
  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0) return;
    const double c = std::sqrt(weight) * ctx.fps * ctx.fps;
    // Coordinate-wise, so one cost per span: Ceres gets span-sized diagonal blocks.
    std::vector<std::vector<double>> scales(static_cast<size_t>(ctx.layout->num_spans()));
    for (int sp = 0; sp < ctx.layout->num_spans(); ++sp) {
      const FrameSpan& span = ctx.layout->span(sp);
      for (int k = 0; k < span.size; ++k) {
        scales[static_cast<size_t>(sp)].push_back(
            c * (span.offset + k < kRootColumns ? root_scale_ : 1.0));
      }
    }
    for (int i = 1; i + 1 < ctx.frames(); ++i) {
      for (int sp = 0; sp < ctx.layout->num_spans(); ++sp) {
        ctx.AddOnSpans(new AccelerationCost(scales[static_cast<size_t>(sp)]),
                       {ctx.Span(i - 1, sp), ctx.Span(i, sp), ctx.Span(i + 1, sp)});
      }
    }
  }

 private:
  const double root_scale_;
};

}  // namespace

LossInfo SmoothnessLossInfo() {
  curation::ParamDecls d;
  d.Double("root_scale", 1.0, 0.0, 1e6,
           "weight of the root's acceleration (per m/s^2) relative to the joints' (per rad/s^2)");
  return {"smoothness",
          "joint and root accelerations by second differences, sum of squares ((rad/s^2)^2)",
          std::move(d),
          [](const curation::Params& p) { return std::make_unique<SmoothnessLoss>(p); }};
}

}  // namespace ikeer::retarget
