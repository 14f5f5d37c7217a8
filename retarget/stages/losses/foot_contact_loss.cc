// Loss `foot_contact`: while the human foot is in contact (ground_contact.h), the robot's sole
// points rest on the floor z = 0 (the targets are shifted so the human's planted soles are
// there): per contact frame and sole point, r = √w(t) · z_W (m), w(t) the foot's ramped
// contact weight (contact_weights.h), so the term fades in and out over a few frames around a
// contact change instead of switching (a switch makes the pelvis step). Points below the floor
// count as much as points above it, so the foot neither hovers nor sinks.
// Off contact (w(t) = 0: the human foot is moving) the sole clears the floor instead: per sole
// point a hinge r = √weight · min(0, z_W − swing_clearance_m), zero once the point is that high.
// A robot foot that moves while touching the floor slides on it (on the CMU clips, soles swinging
// within 2.5 mm of the floor at 1–3 m/s were two thirds of the skating left after pinning); a
// human foot brushing the floor at speed is not a contact the robot can make.
#include <algorithm>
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
  // `clearance`: one per point; NaN = a contact point (r = s · z), else a swing point
  // (r = s · min(0, z − clearance)).
  SoleHeightCost(FrameKinematics* fk, std::vector<BodyPoint> points, const Eigen::Matrix3d& R_WR,
                 std::vector<double> sqrt_weight, std::vector<double> clearance)
      : fk_(*fk),
        points_(std::move(points)),
        R_WR_(R_WR),
        s_(std::move(sqrt_weight)),
        clearance_(std::move(clearance)) {
    set_num_residuals(static_cast<int>(points_.size()));
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    fk_.Update(R_WR_, x[0]);
    const int n = fk_.block_size();
    for (size_t k = 0; k < points_.size(); ++k) {
      const double z = fk_.Position(points_[k]).z();
      const bool swing = !std::isnan(clearance_[k]);
      const bool active = !swing || z < clearance_[k];
      residuals[k] = !swing ? s_[k] * z : active ? s_[k] * (z - clearance_[k]) : 0.0;
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        double* row = jacobians[0] + k * static_cast<size_t>(n);
        if (!active) {
          std::fill(row, row + n, 0.0);
          continue;
        }
        const Eigen::MatrixXd& J = fk_.Jacobian(points_[k]);
        for (int c = 0; c < n; ++c) row[c] = s_[k] * J(2, c);
      }
    }
    return true;
  }

 private:
  FrameKinematics& fk_;  // the loss's; it outlives the problem
  const std::vector<BodyPoint> points_;
  const Eigen::Matrix3d R_WR_;
  const std::vector<double> s_;
  const std::vector<double> clearance_;
};

class FootContactLoss : public Loss {
 public:
  explicit FootContactLoss(const curation::Params& p)
      : clearance_(p.GetDouble("swing_clearance_m")) {}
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
      std::vector<double> clearance;
      for (int side = 0; side < 2; ++side) {
        const double w = ContactWeight(ctx, ctx.begin + i, side);
        const auto& s = soles_[static_cast<size_t>(side)];
        if (w > 0.0) {
          points.insert(points.end(), s.begin(), s.end());
          sqrt_w.insert(sqrt_w.end(), s.size(), std::sqrt(weight * w));
          clearance.insert(clearance.end(), s.size(), std::nan(""));
        } else if (clearance_ > 0.0) {
          points.insert(points.end(), s.begin(), s.end());
          sqrt_w.insert(sqrt_w.end(), s.size(), std::sqrt(weight));
          clearance.insert(clearance.end(), s.size(), clearance_);
        }
      }
      if (points.empty()) continue;
      std::vector<int> bodies;
      for (const BodyPoint& p : points) bodies.push_back(p.body);
      ctx.Add(new SoleHeightCost(fk_.get(), std::move(points), ctx.R_WR[static_cast<size_t>(i)],
                                 std::move(sqrt_w), std::move(clearance)),
              {ctx.x[static_cast<size_t>(i)]}, ctx.SpansMoving(bodies));
    }
  }

 private:
  const double clearance_;  // swing_clearance_m; 0 = swing feet are free
  std::array<std::vector<BodyPoint>, 2> soles_;
  std::unique_ptr<FrameKinematics> fk_;  // scratch shared by this loss's costs
};

}  // namespace

LossInfo FootContactLossInfo() {
  curation::ParamDecls d;
  d.Double("swing_clearance_m", 0.005, 0.0, 0.1,
           "off contact, every sole point at least this high (hinge; 0: swing feet free): a "
           "foot that moves must not touch the floor (the skating band is 0.0025 m)");
  return {"foot_contact",
          "robot sole points at z = 0 where the human foot is in contact, by the ramped contact "
          "weight, and above swing_clearance_m where it is not (m^2)",
          std::move(d),
          [](const curation::Params& p) { return std::make_unique<FootContactLoss>(p); }};
}

}  // namespace ikeer::retarget
