// An example loss plug-in (curation/core/plugin.h, retarget/stages/losses/loss.h): it registers
// the loss `pelvis_height`, which pulls the robot's root (pelvis) height toward a parameter,
// exactly as a user's plug-in would. The engine tests list it under `plugins:` and use it in an
// ikeer_refine stage to show that a plug-in loss changes the result.
//
//   - stage: ikeer_refine
//     params:
//       losses:
//         - {loss: keypoints, weight: 1}
//         - {loss: pelvis_height, weight: 100, params: {z_m: 0.9}}
#include <cmath>
#include <memory>

#include "curation/core/plugin.h"
#include "retarget/stages/losses/loss.h"
#include "retarget/stages/losses/loss_registry.h"

namespace {

using ikeer::retarget::LossContext;

// r = s (z_WR − z*), one residual per frame on that frame's block; z_WR is x[2].
class HeightCost final : public ceres::CostFunction {
 public:
  HeightCost(double sqrt_weight, double z, int block_size) : s_(sqrt_weight), z_(z) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(block_size);
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    residuals[0] = s_ * (x[0][2] - z_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      const int n = parameter_block_sizes()[0];
      for (int i = 0; i < n; ++i) jacobians[0][i] = 0.0;
      jacobians[0][2] = s_;
    }
    return true;
  }

 private:
  const double s_, z_;
};

class PelvisHeight : public ikeer::retarget::Loss {
 public:
  explicit PelvisHeight(const ikeer::curation::Params& p) : z_(p.GetDouble("z_m")) {}

  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0) return;
    const double s = std::sqrt(weight);
    for (int i = 0; i < ctx.frames(); ++i) {
      ctx.Add(new HeightCost(s, z_, ctx.block_size), {ctx.x[static_cast<size_t>(i)]});
    }
  }

 private:
  const double z_;
};

}  // namespace

extern "C" int ikeer_plugin_register(ikeer::curation::PluginContext* ctx) {
  if (ctx->abi_version != IKEER_PLUGIN_ABI_VERSION) return 1;
  auto* losses =
      ctx->extensions == nullptr
          ? nullptr
          : ctx->extensions->Find<ikeer::retarget::LossRegistry>(ikeer::retarget::kLossesExtension);
  if (losses == nullptr) return 0;  // a job without refinement: nothing to add
  losses->Register(
      {"pelvis_height", "example plug-in loss: keeps the pelvis (root) at height z_m",
       ikeer::curation::ParamDecls().Double("z_m", 0.75, 0.0, 2.0, "target pelvis height (m)"),
       [](const ikeer::curation::Params& p) { return std::make_unique<PelvisHeight>(p); }});
  return 0;
}
