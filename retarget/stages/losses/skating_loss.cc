// Loss `skating`: no horizontal sole motion while the human foot is in contact. For every pair
// of consecutive frames on which the foot is in contact, per sole point
//   r = √w · (p_xy(t+1) − p_xy(t)) · fps        (m/s, two rows),
// the skating velocity of metrics.md, squared; w = the smaller of the foot's ramped contact
// weights at t and t+1 (contact_weights.h), so the term fades in and out around a contact
// change instead of switching.
#include <algorithm>
#include <cmath>
#include <memory>

#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/foot_points.h"

namespace ikeer::retarget {
namespace {

class SoleSlideCost final : public ceres::CostFunction {
 public:
  // `fk`: the loss's scratch, shared by its costs (evaluated one at a time).
  SoleSlideCost(FrameKinematics* fk, std::vector<BodyPoint> points, const Eigen::Matrix3d& R_WR0,
                const Eigen::Matrix3d& R_WR1, double fps, std::vector<double> sqrt_weight)
      : fk_(*fk),
        points_(std::move(points)),
        R_WR0_(R_WR0),
        R_WR1_(R_WR1),
        s_(std::move(sqrt_weight)) {
    for (double& s : s_) s *= fps;  // one per point
    set_num_residuals(2 * static_cast<int>(points_.size()));
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = fk_.block_size();
    const size_t K = points_.size();
    for (int b = 0; b < 2; ++b) {
      const double sign = b == 0 ? -1.0 : 1.0;
      fk_.Update(b == 0 ? R_WR0_ : R_WR1_, x[b]);
      for (size_t k = 0; k < K; ++k) {
        const Eigen::Vector3d p = fk_.Position(points_[k]);
        for (int a = 0; a < 2; ++a) {
          if (b == 0) residuals[2 * k + a] = 0.0;
          residuals[2 * k + a] += sign * s_[k] * p(a);
        }
        if (jacobians != nullptr && jacobians[b] != nullptr) {
          const Eigen::MatrixXd& J = fk_.Jacobian(points_[k]);
          for (int a = 0; a < 2; ++a) {
            for (int c = 0; c < n; ++c) jacobians[b][(2 * k + a) * n + c] = sign * s_[k] * J(a, c);
          }
        }
      }
    }
    return true;
  }

 private:
  FrameKinematics& fk_;  // the loss's; it outlives the problem
  const std::vector<BodyPoint> points_;
  const Eigen::Matrix3d R_WR0_, R_WR1_;
  std::vector<double> s_;
};

class SkatingLoss : public Loss {
 private:
  std::unique_ptr<FrameKinematics> fk_;  // scratch shared by this loss's costs

 public:
  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0 || ctx.contacts->rows() == 0) return;
    const std::array<std::vector<BodyPoint>, 2> soles = SolePoints(*ctx.robot);
    if (!fk_) fk_ = std::make_unique<FrameKinematics>(*ctx.model);
    for (int i = 0; i + 1 < ctx.frames(); ++i) {
      std::vector<BodyPoint> points;
      std::vector<double> sqrt_w;
      for (int side = 0; side < 2; ++side) {
        const int t = ctx.begin + i;
        const double w = std::min(ContactWeight(ctx, t, side), ContactWeight(ctx, t + 1, side));
        if (w > 0.0) {
          const auto& s = soles[static_cast<size_t>(side)];
          points.insert(points.end(), s.begin(), s.end());
          sqrt_w.insert(sqrt_w.end(), s.size(), std::sqrt(weight * w));
        }
      }
      if (points.empty()) continue;
      const size_t u = static_cast<size_t>(i);
      std::vector<int> bodies;
      for (const BodyPoint& p : points) bodies.push_back(p.body);
      ctx.Add(new SoleSlideCost(fk_.get(), std::move(points), ctx.R_WR[u], ctx.R_WR[u + 1], ctx.fps,
                                std::move(sqrt_w)),
              {ctx.x[u], ctx.x[u + 1]}, ctx.SpansMoving(bodies));
    }
  }
};

}  // namespace

LossInfo SkatingLossInfo() {
  return {"skating", "horizontal sole speed on consecutive human contact frames ((m/s)^2)",
          curation::ParamDecls(),
          [](const curation::Params&) { return std::make_unique<SkatingLoss>(); }};
}

}  // namespace ikeer::retarget
