// Loss `keypoints`: the keypoint tracking term of ik_init, kept in the refinement so something
// anchors the pose: per frame Σ_i w_i^p ‖p_i* − p_i‖² + w_i^r ‖R_i* − R_i‖²_F with the keypoint
// map's `refine` weights (scaled by the loss's own scales). The residuals and analytic
// Jacobian are IkSolver::EvaluateTasks' (ik_solver.h): the task rows, without the regulariser.
#include <cmath>

#include "retarget/stages/losses/builtin_losses.h"

namespace ikeer::retarget {
namespace {

class KeypointCost final : public ceres::CostFunction {
 public:
  KeypointCost(IkSolver* solver, const RetargetTargets& targets, int t, const Eigen::Matrix3d& R_WR,
               double sqrt_weight)
      : solver_(solver), targets_(targets), t_(t), R_WR_(R_WR), sqrt_weight_(sqrt_weight) {
    set_num_residuals(solver->num_task_residuals());
    mutable_parameter_block_sizes()->push_back(kRootColumns + solver->model().num_q());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = kRootColumns + solver_->model().num_q();
    const int m = num_residuals();
    double* J = jacobians != nullptr ? jacobians[0] : nullptr;
    solver_->EvaluateTasks(R_WR_, parameters[0], targets_.positions(t_), targets_.rotations(t_),
                           residuals, J);
    for (int r = 0; r < m; ++r) residuals[r] *= sqrt_weight_;
    if (J != nullptr) {
      for (int k = 0; k < m * n; ++k) J[k] *= sqrt_weight_;
    }
    return true;
  }

 private:
  IkSolver* solver_;
  const RetargetTargets& targets_;
  const int t_;
  const Eigen::Matrix3d R_WR_;
  const double sqrt_weight_;
};

class KeypointLoss : public Loss {
 public:
  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0 || ctx.keypoint_solver->num_residuals() == 0) return;
    const double s = std::sqrt(weight);
    for (int i = 0; i < ctx.frames(); ++i) {
      ctx.Add(new KeypointCost(ctx.keypoint_solver, *ctx.targets, ctx.begin + i,
                               ctx.R_WR[static_cast<size_t>(i)], s),
              {ctx.x[static_cast<size_t>(i)]});
    }
  }
};

}  // namespace

LossInfo KeypointLossInfo() {
  return {"keypoints",
          "keypoint tracking as in ik_init, with the keypoint map's `refine` weights "
          "(position and rotation scales are ikeer_refine parameters)",
          curation::ParamDecls(),
          [](const curation::Params&) { return std::make_unique<KeypointLoss>(); }};
}

}  // namespace ikeer::retarget
