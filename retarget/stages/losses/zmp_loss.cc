// Loss `zmp`: the zero-moment point stays inside the support polygon while both feet are planted
// (double support), so the refined motion is dynamically balanced where the robot_attributes
// balance check (filters/balance.h) judges it. Per window frame t with both human feet in
// contact (and frames t − 1, t + 1 in the window):
//   r = √(w c) · max(0, max_k (n_kᵀ p − b_k) + margin_m)        (m),
// with p the point-mass ZMP on the floor z = 0 of the CoM c and its acceleration
// a = (c(t+1) − 2 c(t) + c(t−1)) · fps²,
//   p_xy = c_xy − c_z a_xy / (a_z + g),
// (n_k, b_k) the support polygon's edges as outward half-planes n_kᵀ p ≤ b_k (the convex hull
// of both soles' contact points at the iterate the problem is built at; the soles are pinned on
// contact frames, so the polygon hardly moves within an outer iteration), and c the smaller of
// the two feet's ramped contact weights (contact_weights.h). The hinge is on the most violated
// edge: zero once the ZMP is margin_m inside every edge.
//
// Why point mass: the check's ZMP adds the centroidal angular-momentum rate L̇, which needs
// every body's velocity over five frames; its share is small while both feet are down and the
// motion is gestures (the arms' L̇ against a 35 kg robot), and the point-mass ZMP's Jacobian is
// the CoM Jacobian of three frames.
//
// Near free fall (f = a_z + g → 0, the feet carry no load) the ZMP runs off to infinity. f is
// clamped at 0.1 g: skipping those frames instead let the optimiser "balance" a sway by
// dropping the CoM at 0.9 g (1 cm of second difference per frame at 30 fps, cheap for the
// keypoints), which the balance check would then count as unloaded; clamped, a smaller f only
// moves the ZMP further out, so the loss asks for load, not for falling.
//
// Jacobian (s = n_kᵀ p for the active edge k, h = c_z, f = a_z + g; at the clamp ∂f = 0):
//   ds = n_kᵀ dc_xy − (n_kᵀ a_xy / f) dc_z + vᵀ da,   v = (−h n_k / f, h n_kᵀ a_xy / f²),
//   da = fps² (dc(t+1) − 2 dc(t) + dc(t−1)),   dc(τ) = J_Cm(τ) dx(τ).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "retarget/robot_kinematics.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/foot_points.h"
#include "retarget/support_polygon.h"

namespace ikeer::retarget {
namespace {

// A convex polygon as outward half-planes n_kᵀ p <= b_k.
struct HalfPlanes {
  std::vector<Eigen::Vector2d> n;
  std::vector<double> b;
};

// The edges of a counter-clockwise hull (ConvexHull's order); empty for fewer than 3 vertices.
HalfPlanes EdgesOf(const std::vector<Eigen::Vector2d>& hull) {
  HalfPlanes h;
  if (hull.size() < 3) return h;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& e = hull[(i + 1) % hull.size()] - a;
    const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();  // right of a CCW edge
    h.n.push_back(n);
    h.b.push_back(n.dot(a));
  }
  return h;
}

// The point-mass ZMP of the middle of three frames and its derivatives.
class ZmpCost final : public ceres::CostFunction {
 public:
  // `fk`: the loss's scratch, shared by its costs (evaluated one at a time).
  ZmpCost(FrameKinematics* fk, std::array<Eigen::Matrix3d, 3> R_WR, HalfPlanes polygon, double fps,
          double margin_m, double sqrt_weight)
      : fk_(*fk),
        R_WR_(std::move(R_WR)),
        polygon_(std::move(polygon)),
        fps2_(fps * fps),
        margin_(margin_m),
        s_(sqrt_weight) {
    set_num_residuals(1);
    for (int b = 0; b < 3; ++b) mutable_parameter_block_sizes()->push_back(fk_.block_size());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = fk_.block_size();
    std::array<Eigen::Vector3d, 3> c;
    for (int b = 0; b < 3; ++b) {
      fk_.Update(R_WR_[static_cast<size_t>(b)], x[b]);
      c[static_cast<size_t>(b)] = fk_.CenterOfMassPosition();
    }
    const Eigen::Vector3d a = fps2_ * (c[2] - 2.0 * c[1] + c[0]);
    const bool clamped = !(a.z() + kStandardGravity > kMinLoad * kStandardGravity);
    const double f = clamped ? kMinLoad * kStandardGravity : a.z() + kStandardGravity;
    const double h = c[1].z();
    residuals[0] = 0.0;
    const bool want = jacobians != nullptr;
    if (want) {
      for (int b = 0; b < 3; ++b) {
        if (jacobians[b] != nullptr) std::fill(jacobians[b], jacobians[b] + n, 0.0);
      }
    }
    const Eigen::Vector2d p = c[1].head<2>() - (h / f) * a.head<2>();
    size_t k_max = 0;
    double worst = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < polygon_.n.size(); ++k) {
      const double v = polygon_.n[k].dot(p) - polygon_.b[k];
      if (v > worst) {
        worst = v;
        k_max = k;
      }
    }
    const double violation = worst + margin_;
    if (!(violation > 0.0)) return true;
    residuals[0] = s_ * violation;
    if (!want) return true;
    const Eigen::Vector2d& nk = polygon_.n[k_max];
    const double na = nk.dot(a.head<2>());
    // ∂s/∂c(t) directly (not through a) and ∂s/∂a.
    const Eigen::Vector3d g_c(nk.x(), nk.y(), -na / f);
    const Eigen::Vector3d v(-h * nk.x() / f, -h * nk.y() / f, clamped ? 0.0 : h * na / (f * f));
    const std::array<Eigen::Vector3d, 3> coeff = {fps2_ * v, g_c - 2.0 * fps2_ * v, fps2_ * v};
    for (int b = 0; b < 3; ++b) {
      if (jacobians[b] == nullptr) continue;
      fk_.Update(R_WR_[static_cast<size_t>(b)], x[b]);
      const Eigen::RowVectorXd row =
          coeff[static_cast<size_t>(b)].transpose() * fk_.CenterOfMassJacobian();
      for (int col = 0; col < n; ++col) jacobians[b][col] = s_ * row(col);
    }
    return true;
  }

  // The smallest vertical contact force (f_z / m g) the ZMP is computed with.
  static constexpr double kMinLoad = 0.1;

 private:
  FrameKinematics& fk_;  // the loss's; it outlives the problem
  const std::array<Eigen::Matrix3d, 3> R_WR_;
  const HalfPlanes polygon_;
  const double fps2_, margin_, s_;
};

class ZmpLoss : public Loss {
 public:
  explicit ZmpLoss(const curation::Params& p) : margin_(p.GetDouble("margin_m")) {}

  void AddResiduals(const LossContext& ctx, double weight) override {
    if (weight <= 0.0 || ctx.contacts->rows() == 0 || ctx.frames() < 3) return;
    const std::array<std::vector<BodyPoint>, 2> soles = SolePoints(*ctx.robot);
    if (soles[0].empty() || soles[1].empty()) return;  // needs a left and a right foot
    if (!fk_) fk_ = std::make_unique<FrameKinematics>(*ctx.model);
    for (int i = 1; i + 1 < ctx.frames(); ++i) {
      const int t = ctx.begin + i;
      const double w = std::min(ContactWeight(ctx, t, 0), ContactWeight(ctx, t, 1));
      if (w <= 0.0) continue;
      const size_t u = static_cast<size_t>(i);
      fk_->Update(ctx.R_WR[u], ctx.x[u]);
      std::vector<Eigen::Vector2d> sole_xy;
      for (const auto& side : soles) {
        for (const BodyPoint& p : side) sole_xy.push_back(fk_->Position(p).head<2>());
      }
      HalfPlanes polygon = EdgesOf(ConvexHull(sole_xy));
      if (polygon.n.empty()) continue;
      ctx.Add(new ZmpCost(fk_.get(), {ctx.R_WR[u - 1], ctx.R_WR[u], ctx.R_WR[u + 1]},
                          std::move(polygon), ctx.fps, margin_, std::sqrt(weight * w)),
              {ctx.x[u - 1], ctx.x[u], ctx.x[u + 1]});
    }
  }

 private:
  const double margin_;
  std::unique_ptr<FrameKinematics> fk_;  // scratch shared by this loss's costs
};

}  // namespace

LossInfo ZmpLossInfo() {
  return {"zmp",
          "double support: the point-mass ZMP (CoM and its acceleration) at least margin_m "
          "inside the convex hull of both soles, a hinge on the most violated edge (m^2)",
          curation::ParamDecls().Double(
              "margin_m", 0.01, 0.0, 0.2,
              "the ZMP is held this far inside every edge of the support polygon (m)"),
          [](const curation::Params& p) { return std::make_unique<ZmpLoss>(p); }};
}

}  // namespace ikeer::retarget
