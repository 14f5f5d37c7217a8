// Loss `keypoints`: the keypoint tracking term of ik_init, kept in the refinement so something
// anchors the pose: per frame Σ_i w_i^p ‖p_i* − p_i‖² + w_i^r ‖R_i* − R_i‖²_F with the keypoint
// map's `refine` weights (scaled by the loss's own scales). The residuals and analytic
// Jacobian are IkSolver::Evaluate's (ik_solver.h), without its regulariser.
#include <cmath>

#include "retarget/stages/losses/builtin_losses.h"

namespace ikeer::retarget {
namespace {

class KeypointCost final : public ceres::CostFunction {
 public:
  KeypointCost(IkSolver* solver, const RetargetTargets& targets, int t, const Eigen::Matrix3d& R_WR,
               double sqrt_weight)
      : solver_(solver), targets_(targets), t_(t), R_WR_(R_WR), sqrt_weight_(sqrt_weight) {
    set_num_residuals(solver->num_residuals());
    mutable_parameter_block_sizes()->push_back(kRootColumns + solver->model().num_q());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = kRootColumns + solver_->model().num_q();
    const Eigen::Vector3d p_WR(parameters[0][0], parameters[0][1], parameters[0][2]);
    q_ = Eigen::Map<const Eigen::VectorXd>(parameters[0] + kRootColumns, n - kRootColumns);
    const bool jac = jacobians != nullptr && jacobians[0] != nullptr;
    solver_->Evaluate(R_WR_, p_WR, q_, targets_.positions(t_), targets_.rotations(t_), nullptr, &r_,
                      jac ? &J_ : nullptr);
    Eigen::Map<Eigen::VectorXd>(residuals, num_residuals()) = sqrt_weight_ * r_;
    if (jac) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], num_residuals(), n) = sqrt_weight_ * J_;
    }
    return true;
  }

 private:
  IkSolver* solver_;
  const RetargetTargets& targets_;
  const int t_;
  const Eigen::Matrix3d R_WR_;
  const double sqrt_weight_;
  mutable Eigen::VectorXd q_, r_;
  mutable Eigen::MatrixXd J_;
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
