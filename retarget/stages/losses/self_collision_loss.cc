// Loss `self_collision`: the robot's links keep apart. On the capsules of the robot's collision
// file (retarget/collision_model.h: the pairs it checks, i.e. the pairs that can touch), per
// frame and close pair (a, b) of signed distance d (surface gap, < 0 when they interpenetrate)
//   r = max(0, margin_m − d)        (m),
// a hinge on the penetration depth plus a margin: zero once the surfaces are margin_m apart, so
// a human hand resting on the thigh becomes a robot hand just beside it. Which pairs: those
// closer than margin_m + activation_m at the iterate the problem is built at (the solver
// rebuilds it every outer iteration), so far-apart pairs cost nothing.
//
// Jacobian (analytic): d = ‖c_a − c_b‖ − r_a − r_b with c_a, c_b the closest points of the two
// segments; d is a minimum over the segment parameters (s, t), so by the envelope theorem
//   ∂d/∂x = n̂ᵀ (J_a(c_a) − J_b(c_b)),   n̂ = (c_a − c_b) / ‖c_a − c_b‖,
// with J_a(c_a) the position Jacobian of the point c_a held fixed to the body of capsule a.
// Each frame's residual block declares the spans that move the bodies of its pairs.
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/frame_kinematics.h"

namespace ikeer::retarget {
namespace {

// World endpoints of capsule c after FK.
struct WorldCapsule {
  Eigen::Vector3d p_WA, p_WB;
};

WorldCapsule ToWorld(const Pose<double>& X_WB, const CollisionCapsule& c) {
  return {TransformPoint(X_WB, c.p_BA), TransformPoint(X_WB, c.p_BB)};
}

CapsulePairGeometry Geometry(const WorldCapsule& a, double radius_a, const WorldCapsule& b,
                             double radius_b) {
  return CapsulePair(a.p_WA, a.p_WB, radius_a, b.p_WA, b.p_WB, radius_b);
}

class PairPenetrationCost final : public ceres::CostFunction {
 public:
  // `fk`: the loss's scratch, shared by its costs (evaluated one at a time); `pairs`: capsule
  // index pairs of `collision`, which outlives the problem.
  PairPenetrationCost(FrameKinematics* fk, const CollisionModel& collision,
                      std::vector<std::pair<int, int>> pairs, const Eigen::Matrix3d& R_WR,
                      double margin_m, double sqrt_weight)
      : fk_(*fk),
        collision_(collision),
        pairs_(std::move(pairs)),
        R_WR_(R_WR),
        margin_(margin_m),
        s_(sqrt_weight) {
    set_num_residuals(static_cast<int>(pairs_.size()));
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    fk_.Update(R_WR_, x[0]);
    const int n = fk_.block_size();
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    for (size_t k = 0; k < pairs_.size(); ++k) {
      const CollisionCapsule& a = collision_.capsule(pairs_[k].first);
      const CollisionCapsule& b = collision_.capsule(pairs_[k].second);
      const CapsulePairGeometry g =
          Geometry(ToWorld(fk_.X_WB(a.body), a), a.radius, ToWorld(fk_.X_WB(b.body), b), b.radius);
      const double penetration = margin_ - g.d;
      residuals[k] = penetration > 0.0 ? s_ * penetration : 0.0;
      if (!want_jacobian) continue;
      double* row = jacobians[0] + k * static_cast<size_t>(n);
      if (penetration <= 0.0) {
        for (int c = 0; c < n; ++c) row[c] = 0.0;
        continue;
      }
      // r = s (margin − d): ∂r/∂x = −s n̂ᵀ (J_a(c_a) − J_b(c_b)). The points are expressed in
      // their bodies so FrameKinematics gives the Jacobian of the point fixed to that body.
      const Eigen::Vector3d p_Aca = fk_.X_WB(a.body).R.transpose() * (g.c_a - fk_.X_WB(a.body).p);
      const Eigen::Vector3d p_Bcb = fk_.X_WB(b.body).R.transpose() * (g.c_b - fk_.X_WB(b.body).p);
      const Eigen::RowVectorXd jn_a = g.n.transpose() * fk_.Jacobian({a.body, p_Aca});
      const Eigen::MatrixXd& J_b = fk_.Jacobian({b.body, p_Bcb});
      for (int c = 0; c < n; ++c) row[c] = -s_ * (jn_a(c) - g.n.dot(J_b.col(c)));
    }
    return true;
  }

 private:
  FrameKinematics& fk_;  // the loss's; it outlives the problem
  const CollisionModel& collision_;
  const std::vector<std::pair<int, int>> pairs_;
  const Eigen::Matrix3d R_WR_;
  const double margin_;
  const double s_;
};

class SelfCollisionLoss : public Loss {
 public:
  explicit SelfCollisionLoss(const curation::Params& p)
      : margin_(p.GetDouble("margin_m")), activation_(p.GetDouble("activation_m")) {}

  void Bind(const RobotDescription& robot, const KeypointMap&) override {
    if (robot.collision_path.empty()) {
      throw Error("loss self_collision: robot description " + robot.yaml_path.string() +
                  " has no `collision` file (self-collision capsules)");
    }
    collision_ =
        std::make_unique<CollisionModel>(CollisionModel::Load(robot.collision_path, robot.model));
  }

  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0) return;
    if (!collision_) Bind(*ctx.robot, *ctx.map);
    if (!fk_) fk_ = std::make_unique<FrameKinematics>(*ctx.model);
    const std::vector<CollisionCapsule>& capsules = collision_->capsules();
    std::vector<WorldCapsule> world(capsules.size());
    for (int i = 0; i < ctx.frames(); ++i) {
      const size_t u = static_cast<size_t>(i);
      fk_->Update(ctx.R_WR[u], ctx.x[u]);
      for (size_t c = 0; c < capsules.size(); ++c) {
        world[c] = ToWorld(fk_->X_WB(capsules[c].body), capsules[c]);
      }
      std::vector<std::pair<int, int>> close;
      std::vector<int> bodies;
      for (const auto& [a, b] : collision_->pairs()) {
        const double d = Geometry(world[static_cast<size_t>(a)], capsules[a].radius,
                                  world[static_cast<size_t>(b)], capsules[b].radius)
                             .d;
        if (d < margin_ + activation_) {
          close.emplace_back(a, b);
          bodies.push_back(capsules[a].body);
          bodies.push_back(capsules[b].body);
        }
      }
      if (close.empty()) continue;
      ctx.Add(new PairPenetrationCost(fk_.get(), *collision_, std::move(close), ctx.R_WR[u],
                                      margin_, std::sqrt(weight)),
              {ctx.x[u]}, ctx.layout != nullptr ? ctx.SpansMoving(bodies) : std::vector<bool>{});
    }
  }

 private:
  const double margin_, activation_;
  std::unique_ptr<CollisionModel> collision_;
  std::unique_ptr<FrameKinematics> fk_;  // scratch shared by this loss's costs
};

}  // namespace

LossInfo SelfCollisionLossInfo() {
  return {"self_collision",
          "capsule pairs of the robot's collision file closer than margin_m: (margin_m - "
          "signed distance)^2, a hinge on penetration (m^2)",
          curation::ParamDecls()
              .Double("margin_m", 0.01, 0.0, 0.5,
                      "the surfaces are pushed this far apart (m); 0 = only penetration costs")
              .Double("activation_m", 0.03, 0.0, 1.0,
                      "pairs closer than margin_m + this at the iterate the problem is built at "
                      "get a residual (m); farther ones cannot reach the hinge within an outer "
                      "iteration"),
          [](const curation::Params& p) { return std::make_unique<SelfCollisionLoss>(p); }};
}

}  // namespace ikeer::retarget
