// Loss `energy_envelope`: L_EE = 1 − NCC(E_m, E_a) as per-frame residuals; the derivation and
// the choice of fixing (μ, σ) per outer iteration are in energy_envelope.h. Residual of
// interior window frame t, touching x_{t−1} and x_{t+1}:
//   r_t = √w ((‖v_t‖ − μ) / σ − z_a(t)),   v_t = (m(x_{t+1}) − m(x_{t−1})) · fps / 2,
//   ∂r_t/∂x_{t±1} = ± √w / σ · fps / 2 · Σ_k v̂_{t,k}ᵀ (J_k(x_{t±1}) − [I₃ 0]),
// with m the keypoints' positions relative to the pelvis (p_k − p_WR, energy_envelope.h), J_k
// the position Jacobian of keypoint k (its first three columns, ∂p_k/∂p_WR = I₃, cancel) and
// v̂ = v / ‖v‖ (0 when v = 0).
#include <cmath>
#include <memory>

#include "io/error.h"
#include "retarget/metrics/energy_ncc.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/energy_envelope.h"

namespace ikeer::retarget {
namespace {

class EnergyCost final : public ceres::CostFunction {
 public:
  // `fk` and `J`: the loss's scratch, shared by its costs (evaluated one at a time).
  EnergyCost(FrameKinematics* fk, std::vector<std::vector<Eigen::MatrixXd>>* J,
             const std::vector<BodyPoint>& points, const Eigen::Matrix3d& R_WR0,
             const Eigen::Matrix3d& R_WR1, double fps, double mu, double sigma, double z_a,
             double sqrt_weight)
      : fk_(*fk),
        points_(points),
        R_WR0_(R_WR0),
        R_WR1_(R_WR1),
        half_fps_(0.5 * fps),
        mu_(mu),
        sigma_(sigma),
        z_a_(z_a),
        s_(sqrt_weight),
        J_(*J) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
    mutable_parameter_block_sizes()->push_back(fk_.block_size());
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const size_t K = points_.size();
    const bool jac = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
    v_.resize(3 * static_cast<int>(K));
    for (int b = 0; b < 2; ++b) {
      fk_.Update(b == 0 ? R_WR0_ : R_WR1_, x[b]);
      const double sign = b == 0 ? -1.0 : 1.0;
      for (size_t k = 0; k < K; ++k) {
        // Pelvis-relative: the root's translation is not gesture.
        const Eigen::Vector3d p =
            fk_.Position(points_[k]) - Eigen::Vector3d(x[b][0], x[b][1], x[b][2]);
        if (b == 0) v_.segment<3>(3 * static_cast<int>(k)).setZero();
        v_.segment<3>(3 * static_cast<int>(k)) += sign * half_fps_ * p;
        if (jac) {
          Eigen::MatrixXd& J = J_[static_cast<size_t>(b)][k];
          J = fk_.Jacobian(points_[k]);
          J.leftCols<3>() -= Eigen::Matrix3d::Identity();
        }
      }
    }
    const double e = v_.norm();
    residuals[0] = s_ * ((e - mu_) / sigma_ - z_a_);
    if (!jac) return true;
    const int n = fk_.block_size();
    for (int b = 0; b < 2; ++b) {
      if (jacobians[b] == nullptr) continue;
      Eigen::Map<Eigen::RowVectorXd> row(jacobians[b], n);
      row.setZero();
      if (e == 0.0) continue;
      const double c = (b == 0 ? -1.0 : 1.0) * s_ / sigma_ * half_fps_ / e;
      for (size_t k = 0; k < K; ++k) {
        row +=
            c * v_.segment<3>(3 * static_cast<int>(k)).transpose() * J_[static_cast<size_t>(b)][k];
      }
    }
    return true;
  }

 private:
  FrameKinematics& fk_;                   // the loss's; it outlives the problem
  const std::vector<BodyPoint>& points_;  // owned by the loss, which outlives the problem
  const Eigen::Matrix3d R_WR0_, R_WR1_;
  const double half_fps_, mu_, sigma_, z_a_, s_;
  mutable Eigen::VectorXd v_;
  std::vector<std::vector<Eigen::MatrixXd>>& J_;
};

class EnergyEnvelopeLoss : public Loss {
 public:
  explicit EnergyEnvelopeLoss(const curation::Params& p)
      : names_(p.GetStringList("keypoints")), min_std_(p.GetDouble("min_std")) {}

  void Bind(const RobotDescription&, const KeypointMap& map) override {
    points_.clear();
    // Default: the map's upper-body energy set, the points the NCC metrics report.
    std::vector<std::string> names = names_;
    if (names.empty()) {
      for (int k : map.metrics().energy) names.push_back(map.keypoint(k).name);
    }
    for (const std::string& name : names) {
      int k = -1;
      try {
        k = map.KeypointIndex(name);
      } catch (const Error& e) {
        throw Error("loss energy_envelope: params.keypoints: " + std::string(e.what()));
      }
      points_.push_back({map.keypoint(k).body, map.keypoint(k).p_BP});
    }
  }

  void AddResiduals(const LossContext& ctx, double weight) override {
    const int n = ctx.frames();
    if (weight <= 0.0 || n < 3 || ctx.audio_energy->size() < ctx.end) return;
    if (points_.empty()) Bind(*ctx.robot, *ctx.map);
    // z_a over the window's interior frames; a flat envelope carries no timing: skip.
    const Eigen::VectorXd e_a = ctx.audio_energy->segment(ctx.begin + 1, n - 2);
    const double a_std = std::sqrt((e_a.array() - e_a.mean()).square().mean());
    if (!(a_std > 1e-9)) return;
    const Eigen::VectorXd z_a = ZNormalize(e_a);
    // (μ, σ) of E_m at the current iterate.
    FrameKinematics fk(*ctx.model);
    Eigen::MatrixXd m(n, 3 * static_cast<int>(points_.size()));
    for (int i = 0; i < n; ++i) {
      const double* xi = ctx.x[static_cast<size_t>(i)];
      fk.Update(ctx.R_WR[static_cast<size_t>(i)], xi);
      for (size_t k = 0; k < points_.size(); ++k) {
        m.block<1, 3>(i, 3 * static_cast<int>(k)) =
            (fk.Position(points_[k]) - Eigen::Vector3d(xi[0], xi[1], xi[2])).transpose();
      }
    }
    const Eigen::VectorXd e_m = InteriorMotionEnergy(m, ctx.fps);
    const double mu = e_m.mean();
    const double sigma = std::max(min_std_, std::sqrt((e_m.array() - mu).square().mean()));
    const double s = std::sqrt(weight);
    if (!fk_) fk_ = std::make_unique<FrameKinematics>(*ctx.model);
    J_.assign(2, std::vector<Eigen::MatrixXd>(points_.size()));
    std::vector<int> bodies;
    for (const BodyPoint& p : points_) bodies.push_back(p.body);
    const std::vector<bool> spans = ctx.SpansMoving(bodies);
    for (int i = 1; i + 1 < n; ++i) {
      const size_t u = static_cast<size_t>(i);
      ctx.Add(new EnergyCost(fk_.get(), &J_, points_, ctx.R_WR[u - 1], ctx.R_WR[u + 1], ctx.fps, mu,
                             sigma, z_a(i - 1), s),
              {ctx.x[u - 1], ctx.x[u + 1]}, spans);
    }
  }

 private:
  const std::vector<std::string> names_;
  const double min_std_;
  std::vector<BodyPoint> points_;
  // Scratch shared by this loss's costs (single-threaded evaluation, one loss per worker).
  std::unique_ptr<FrameKinematics> fk_;
  std::vector<std::vector<Eigen::MatrixXd>> J_;
};

}  // namespace

Eigen::MatrixXd PointSignal(const RobotModel& model, const std::vector<BodyPoint>& points,
                            const RobotTrajectory& trajectory) {
  const int T = trajectory.frames();
  Eigen::MatrixXd m(T, 3 * static_cast<int>(points.size()));
  FrameKinematics fk(model);
  Eigen::VectorXd x(fk.block_size());
  for (int t = 0; t < T; ++t) {
    x.head<3>() = trajectory.p_WR.row(t).transpose();
    x.tail(model.num_q()) = trajectory.q.row(t).transpose();
    fk.Update(trajectory.R_WR[static_cast<size_t>(t)].toRotationMatrix(), x.data());
    for (size_t k = 0; k < points.size(); ++k) {
      m.block<1, 3>(t, 3 * static_cast<int>(k)) =
          (fk.Position(points[k]) - x.head<3>()).transpose();
    }
  }
  return m;
}

Eigen::VectorXd InteriorMotionEnergy(const Eigen::MatrixXd& signal, double fps) {
  const int T = static_cast<int>(signal.rows());
  if (T < 3) return Eigen::VectorXd();
  Eigen::VectorXd e(T - 2);
  for (int t = 1; t + 1 < T; ++t) {
    e(t - 1) = ((signal.row(t + 1) - signal.row(t - 1)) * (0.5 * fps)).norm();
  }
  return e;
}

LossInfo EnergyEnvelopeLossInfo() {
  curation::ParamDecls d;
  d.StringList("keypoints", {},
               "keypoint-map keypoints whose stacked positions are the motion signal m (empty: "
               "the map's metrics.energy, the points the NCC metrics report)")
      .Double("min_std", 1e-3, 1e-9, 1e3, "floor on the std of E_m (m/s) used to normalise it");
  return {"energy_envelope",
          "L_EE = 1 - NCC(E_m, E_a): motion energy envelope vs audio log-mel energy, as "
          "per-frame residuals (z-normalised at the current iterate per outer iteration)",
          std::move(d),
          [](const curation::Params& p) { return std::make_unique<EnergyEnvelopeLoss>(p); }};
}

}  // namespace ikeer::retarget
