// Loss `foot_contact`: while the human foot is in contact (ground_contact.h), the robot's sole
// points rest on the floor z = 0 (the targets are shifted so the human's planted soles are
// there): per contact frame and sole point, r = √w(t) · z_W (m), w(t) the foot's ramped
// contact weight (contact_weights.h), so the term fades in and out over a few frames around a
// contact change instead of switching (a switch makes the pelvis step). Points below the floor
// count as much as points above it, so the foot neither hovers nor sinks.
#include <cmath>
#include <memory>

#include "io/error.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/foot_points.h"

namespace ikeer::retarget {
namespace {

class SoleHeightCost final : public ceres::CostFunction {
 public:
  // `fk`: the loss's scratch, shared by its costs (evaluated one at a time).
  // `sqrt_weight`: one per point.
  SoleHeightCost(FrameKinematics* fk, std::vector<BodyPoint> points, const Eigen::Matrix3d& R_WR,
                 std::vector<double> sqrt_weight)
      : fk_(*fk), points_(std::move(points)), R_WR_(R_WR), s_(std::move(sqrt_weight)) {
    set_num_residuals(static_cast<int>(points_.size()));
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    fk_.Update(R_WR_, x[0]);
    const int n = fk_.block_size();
    for (size_t k = 0; k < points_.size(); ++k) {
      residuals[k] = s_[k] * fk_.Position(points_[k]).z();
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        const Eigen::MatrixXd& J = fk_.Jacobian(points_[k]);
        for (int c = 0; c < n; ++c) jacobians[0][k * static_cast<size_t>(n) + c] = s_[k] * J(2, c);
      }
    }
    return true;
  }

 private:
  FrameKinematics& fk_;  // the loss's; it outlives the problem
  const std::vector<BodyPoint> points_;
  const Eigen::Matrix3d R_WR_;
  const std::vector<double> s_;
};

class FootContactLoss : public Loss {
 public:
  void Bind(const RobotDescription& robot, const KeypointMap&) override {
    soles_ = SolePoints(robot);
  }
  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0 || ctx.contacts->rows() == 0) return;
    if (soles_[0].empty() && soles_[1].empty()) soles_ = SolePoints(*ctx.robot);
    if (!fk_) fk_ = std::make_unique<FrameKinematics>(*ctx.model);
    for (int i = 0; i < ctx.frames(); ++i) {
      std::vector<BodyPoint> points;
      std::vector<double> sqrt_w;
      for (int side = 0; side < 2; ++side) {
        const double w = ContactWeight(ctx, ctx.begin + i, side);
        if (w > 0.0) {
          const auto& s = soles_[static_cast<size_t>(side)];
          points.insert(points.end(), s.begin(), s.end());
          sqrt_w.insert(sqrt_w.end(), s.size(), std::sqrt(weight * w));
        }
      }
      if (points.empty()) continue;
      std::vector<int> bodies;
      for (const BodyPoint& p : points) bodies.push_back(p.body);
      ctx.Add(new SoleHeightCost(fk_.get(), std::move(points), ctx.R_WR[static_cast<size_t>(i)],
                                 std::move(sqrt_w)),
              {ctx.x[static_cast<size_t>(i)]}, ctx.SpansMoving(bodies));
    }
  }

 private:
  std::array<std::vector<BodyPoint>, 2> soles_;
  std::unique_ptr<FrameKinematics> fk_;  // scratch shared by this loss's costs
};

}  // namespace

LossInfo FootContactLossInfo() {
  return {"foot_contact",
          "robot sole points at z = 0 where the human foot is in contact, by the ramped contact "
          "weight (m^2)",
          curation::ParamDecls(),
          [](const curation::Params&) { return std::make_unique<FootContactLoss>(); }};
}

}  // namespace ikeer::retarget
