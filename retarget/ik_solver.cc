#include "retarget/ik_solver.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {

struct IkSolver::FrameState {
  Eigen::Matrix3d R_WR = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d* p_W_target = nullptr;
  const Eigen::Matrix3d* R_W_target = nullptr;
  Eigen::VectorXd q_reference;
  double sqrt_regularization = 0.0;  // 0: no regulariser this frame
  // This frame's collision rows: capsule index pairs (≤ kIkCollisionRows) of the model.
  std::vector<std::pair<int, int>> collision_pairs;
};

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kTwoSqrt2 = 2.0 * kSqrt2;

// The whole frame objective as one residual block over (p_WR, q), with analytic Jacobians.
//   rows per position task:  √w (p_i(q) − p_i*)                       ∂/∂p_WR = √w I
//   rows per rotation task:  √w 2√2 vec(quat(R_i(q) R_i*ᵀ))  (see below) ∂/∂p_WR = 0
//   num_q rows:              √w_reg (q − q_ref)
//   kIkCollisionRows rows:   √w_c max(0, m − d)   (collision model only; unused rows 0)
//                            ∂/∂(p_WR, q) = −√w_c nᵀ (J_a(c_a) − J_b(c_b))
class IkCost final : public ceres::CostFunction {
 public:
  IkCost(const RobotModel& model, const std::vector<IkTask>& tasks,
         const IkSolver::FrameState& state, int num_residuals, const CollisionModel* collision,
         double collision_weight, double collision_margin)
      : model_(model),
        tasks_(tasks),
        state_(state),
        nq_(model.num_q()),
        collision_(collision),
        sqrt_collision_weight_(std::sqrt(collision_weight)),
        collision_margin_(collision_margin),
        data_(model),
        J_(3, kRootColumns + model.num_q()),
        J_b_(3, kRootColumns + model.num_q()) {
    set_num_residuals(num_residuals);
    mutable_parameter_block_sizes()->push_back(3);
    mutable_parameter_block_sizes()->push_back(nq_);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> p_WR(parameters[0]);
    const Eigen::Map<const Eigen::VectorXd> q(parameters[1], nq_);
    ForwardKinematics(model_, p_WR, state_.R_WR, q, &data_);

    double* J_root = jacobians != nullptr ? jacobians[0] : nullptr;
    double* J_q = jacobians != nullptr ? jacobians[1] : nullptr;
    const int nr = num_residuals();
    if (J_root != nullptr) std::fill(J_root, J_root + 3 * nr, 0.0);
    if (J_q != nullptr) std::fill(J_q, J_q + nq_ * nr, 0.0);
    const bool need_jacobian = J_root != nullptr || J_q != nullptr;

    int row = 0;
    for (size_t i = 0; i < tasks_.size(); ++i) {
      const IkTask& task = tasks_[i];
      if (task.position_weight > 0.0) {
        const double w = std::sqrt(task.position_weight);
        const Eigen::Vector3d p_WP =
            TransformPoint(data_.X_WB[static_cast<size_t>(task.body)], task.p_BP);
        const Eigen::Vector3d e = p_WP - state_.p_W_target[i];
        for (int a = 0; a < 3; ++a) residuals[row + a] = w * e(a);
        if (need_jacobian) {
          BodyPointJacobian(model_, data_, task.body, p_WP, J_);
          for (int a = 0; a < 3; ++a) {
            if (J_root != nullptr) {
              for (int c = 0; c < 3; ++c) J_root[(row + a) * 3 + c] = w * J_(a, c);
            }
            if (J_q != nullptr) {
              for (int j = 0; j < nq_; ++j) {
                J_q[(row + a) * nq_ + j] = w * J_(a, kRootColumns + j);
              }
            }
          }
        }
        row += 3;
      }
      if (task.rotation_weight > 0.0) {
        // r = 2√2 · v, (w, v) the unit quaternion of E = R R*ᵀ with w >= 0: ‖r‖² = 8 sin²(θ/2)
        // = ‖R − R*‖²_F exactly. A perturbation R <- exp([δω]×) R gives E <- exp([δω]×) E,
        // so ∂v/∂δω = ½ (w I − [v]×) and ∂r/∂q_j = √2 (w a_j − v × a_j).
        const double w = std::sqrt(task.rotation_weight);
        const Eigen::Matrix3d R_WF = FramePose(model_, data_, task.frame).R;
        Eigen::Quaterniond e(Eigen::Matrix3d(R_WF * state_.R_W_target[i].transpose()));
        if (e.w() < 0.0) e.coeffs() = -e.coeffs();
        const Eigen::Vector3d v = e.vec();
        for (int a = 0; a < 3; ++a) residuals[row + a] = w * kTwoSqrt2 * v(a);
        if (J_q != nullptr) {
          FrameAngularJacobian(model_, data_, task.frame, J_);
          for (int j = 0; j < nq_; ++j) {
            const Eigen::Vector3d a_W = J_.col(kRootColumns + j);
            if (a_W.squaredNorm() == 0.0) continue;  // joint not on this frame's path
            const Eigen::Vector3d d = kSqrt2 * (e.w() * a_W - v.cross(a_W));
            for (int a = 0; a < 3; ++a) J_q[(row + a) * nq_ + j] = w * d(a);
          }
        }
        row += 3;
      }
    }
    const double wr = state_.sqrt_regularization;
    for (int j = 0; j < nq_; ++j) {
      residuals[row + j] = wr > 0.0 ? wr * (q(j) - state_.q_reference(j)) : 0.0;
      if (J_q != nullptr) J_q[(row + j) * nq_ + j] = wr;
    }
    row += nq_;
    if (collision_ != nullptr) {
      // Rows past the frame's pairs stay 0 (residuals and Jacobians).
      for (int k = 0; k < kIkCollisionRows; ++k) residuals[row + k] = 0.0;
      for (size_t k = 0; k < state_.collision_pairs.size(); ++k) {
        CollisionRow(state_.collision_pairs[k], row + static_cast<int>(k), residuals, J_root, J_q);
      }
    }
    return true;
  }

 private:
  // One self-collision row at the current FK pass (data_).
  void CollisionRow(const std::pair<int, int>& pair, int row, double* residuals, double* J_root,
                    double* J_q) const {
    const CollisionCapsule& a = collision_->capsule(pair.first);
    const CollisionCapsule& b = collision_->capsule(pair.second);
    const Pose<double>& X_WA = data_.X_WB[static_cast<size_t>(a.body)];
    const Pose<double>& X_WB = data_.X_WB[static_cast<size_t>(b.body)];
    const CapsulePairGeometry g =
        CapsulePair(TransformPoint(X_WA, a.p_BA), TransformPoint(X_WA, a.p_BB), a.radius,
                    TransformPoint(X_WB, b.p_BA), TransformPoint(X_WB, b.p_BB), b.radius);
    const double penetration = collision_margin_ - g.d;
    if (penetration <= 0.0) return;  // the row stays 0
    const double w = sqrt_collision_weight_;
    residuals[row] = w * penetration;
    if (J_root == nullptr && J_q == nullptr) return;
    BodyPointJacobian(model_, data_, a.body, g.c_a, J_);
    BodyPointJacobian(model_, data_, b.body, g.c_b, J_b_);
    const Eigen::RowVectorXd dd = g.n.transpose() * (J_ - J_b_);  // ∂d/∂(p_WR, q)
    if (J_root != nullptr) {
      for (int c = 0; c < 3; ++c) J_root[row * 3 + c] = -w * dd(c);
    }
    if (J_q != nullptr) {
      for (int j = 0; j < nq_; ++j) J_q[row * nq_ + j] = -w * dd(kRootColumns + j);
    }
  }

  const RobotModel& model_;
  const std::vector<IkTask>& tasks_;
  const IkSolver::FrameState& state_;
  const int nq_;
  const CollisionModel* collision_;
  const double sqrt_collision_weight_;
  const double collision_margin_;
  mutable RobotData<double> data_;
  mutable Eigen::MatrixXd J_;
  mutable Eigen::MatrixXd J_b_;
};

double RotationAngle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  const double c = std::clamp(((R_a.transpose() * R_b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace

IkSolver::IkSolver(const RobotModel& model, std::vector<IkTask> tasks, const IkOptions& options,
                   const CollisionModel* collision)
    : model_(model),
      tasks_(std::move(tasks)),
      options_(options),
      lower_(model.lower_limits()),
      upper_(model.upper_limits()),
      state_(std::make_unique<FrameState>()),
      error_data_(model),
      root_(3, 0.0),
      q_(static_cast<size_t>(model.num_q()), 0.0) {
  for (const IkTask& task : tasks_) {
    if (task.body < 0 || task.body >= model.num_bodies()) {
      throw Error("IkSolver: task '" + task.name + "' is on body " + std::to_string(task.body) +
                  ", robot '" + model.name() + "' has " + std::to_string(model.num_bodies()));
    }
    if (task.frame < 0 || task.frame >= model.num_frames()) {
      throw Error("IkSolver: task '" + task.name + "' tracks frame " + std::to_string(task.frame) +
                  ", robot '" + model.name() + "' has " + std::to_string(model.num_frames()));
    }
    if (!(task.position_weight >= 0.0) || !(task.rotation_weight >= 0.0) ||
        !std::isfinite(task.position_weight) || !std::isfinite(task.rotation_weight)) {
      throw Error("IkSolver: task '" + task.name + "' has a negative or non-finite weight");
    }
    if (task.position_weight > 0.0) num_residuals_ += 3;
    if (task.rotation_weight > 0.0) num_residuals_ += 3;
  }
  if (!(options_.regularization >= 0.0) || options_.max_iterations < 0 ||
      options_.cold_start_iterations < 0) {
    throw Error("IkSolver: regularization and iteration counts must be >= 0");
  }
  num_residuals_ += model.num_q();
  if (!(options_.self_collision_weight >= 0.0) || !std::isfinite(options_.self_collision_weight) ||
      !(options_.self_collision_margin_m >= 0.0) ||
      !(options_.self_collision_activation_m >= 0.0)) {
    throw Error("IkSolver: the self-collision weight, margin and activation must be >= 0");
  }
  if (options_.self_collision_weight > 0.0) {
    if (collision == nullptr) {
      throw Error("IkSolver: a self-collision weight needs the robot's collision model");
    }
    collision_ = collision;
    collision_rows_ = kIkCollisionRows;
    num_residuals_ += collision_rows_;
  }
  state_->q_reference = Eigen::VectorXd::Zero(model.num_q());

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_ = std::make_unique<ceres::Problem>(problem_options);
  IkCost* cost = new IkCost(model_, tasks_, *state_, num_residuals_, collision_,
                            options_.self_collision_weight, options_.self_collision_margin_m);
  cost_ = cost;
  problem_->AddResidualBlock(cost, nullptr, root_.data(), q_.data());
  for (int j = 0; j < model.num_q(); ++j) {
    if (std::isfinite(lower_(j))) problem_->SetParameterLowerBound(q_.data(), j, lower_(j));
    if (std::isfinite(upper_(j))) problem_->SetParameterUpperBound(q_.data(), j, upper_(j));
  }
}

IkSolver::~IkSolver() = default;

Eigen::VectorXd IkSolver::ClampToLimits(const Eigen::VectorXd& q) const {
  if (q.size() != model_.num_q()) {
    throw Error("IkSolver: q has " + std::to_string(q.size()) + " entries, robot '" +
                model_.name() + "' has " + std::to_string(model_.num_q()) + " joints");
  }
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

IkFrameResult IkSolver::Solve(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d* p_W_target,
                              const Eigen::Matrix3d* R_W_target, const Eigen::VectorXd* q_reference,
                              int max_iterations, Eigen::Vector3d* p_WR, Eigen::VectorXd* q) {
  const Eigen::VectorXd q0 = ClampToLimits(*q);
  for (int a = 0; a < 3; ++a) root_[static_cast<size_t>(a)] = (*p_WR)(a);
  for (int j = 0; j < model_.num_q(); ++j) q_[static_cast<size_t>(j)] = q0(j);
  SetFrame(R_WR, p_W_target, R_W_target, q_reference);
  SelectCollisionPairs(R_WR, *p_WR, q0);

  ceres::Solver::Options so;
  so.linear_solver_type = options_.dense_qr ? ceres::DENSE_QR : ceres::DENSE_NORMAL_CHOLESKY;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.num_threads = 1;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = options_.function_tolerance;
  so.gradient_tolerance = options_.gradient_tolerance;
  so.parameter_tolerance = options_.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;

  IkFrameResult result;
  // The pairs are chosen at the start; a solve that travels far (a cold start, a hand swinging
  // ~10 cm in a frame) can bring a pair that had no row into the margin. Then the pairs are
  // chosen again at the solution and the solve continues from there (at most twice more).
  constexpr int kMaxCollisionRounds = 3;
  for (int round = 0; round < kMaxCollisionRounds; ++round) {
    ceres::Solver::Summary summary;
    ceres::Solve(so, problem_.get(), &summary);
    result.iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
    result.cost = summary.final_cost;
    result.usable = summary.IsSolutionUsable();
    if (!result.usable || collision_ == nullptr) break;
    const Eigen::Map<const Eigen::Vector3d> p_now(root_.data());
    const Eigen::Map<const Eigen::VectorXd> q_now(q_.data(), model_.num_q());
    if (!MissedCollisionPair(R_WR, p_now, q_now)) break;
    SelectCollisionPairs(R_WR, p_now, q_now);
  }
  if (result.usable) {
    for (int a = 0; a < 3; ++a) (*p_WR)(a) = root_[static_cast<size_t>(a)];
    for (int j = 0; j < model_.num_q(); ++j) (*q)(j) = q_[static_cast<size_t>(j)];
  } else {
    *q = q0;
  }
  return result;
}

bool IkSolver::MissedCollisionPair(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                                   const Eigen::VectorXd& q) {
  ForwardKinematics(model_, p_WR, R_WR, q, &error_data_);
  const std::vector<double> d = collision_->PairDistances(error_data_);
  const std::vector<std::pair<int, int>>& pairs = collision_->pairs();
  const std::vector<std::pair<int, int>>& rows = state_->collision_pairs;
  for (size_t k = 0; k < d.size(); ++k) {
    if (d[k] >= options_.self_collision_margin_m) continue;
    if (std::find(rows.begin(), rows.end(), pairs[k]) == rows.end()) return true;
  }
  return false;
}

void IkSolver::SetFrame(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d* p_W_target,
                        const Eigen::Matrix3d* R_W_target, const Eigen::VectorXd* q_reference) {
  state_->R_WR = R_WR;
  state_->p_W_target = p_W_target;
  state_->R_W_target = R_W_target;
  if (q_reference != nullptr && options_.regularization > 0.0) {
    if (q_reference->size() != model_.num_q()) {
      throw Error("IkSolver: q_reference has " + std::to_string(q_reference->size()) +
                  " entries, robot '" + model_.name() + "' has " + std::to_string(model_.num_q()));
    }
    state_->q_reference = *q_reference;
    state_->sqrt_regularization = std::sqrt(options_.regularization);
  } else {
    state_->sqrt_regularization = 0.0;
  }
}

void IkSolver::SelectCollisionPairs(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                                    const Eigen::VectorXd& q) {
  state_->collision_pairs.clear();
  if (collision_ == nullptr) return;
  ForwardKinematics(model_, p_WR, R_WR, q, &error_data_);
  const std::vector<double> d = collision_->PairDistances(error_data_);
  const double reach = options_.self_collision_margin_m + options_.self_collision_activation_m;
  std::vector<int> near;
  for (size_t k = 0; k < d.size(); ++k) {
    if (d[k] < reach) near.push_back(static_cast<int>(k));
  }
  // The closest first; ties by pair index, so the choice is deterministic.
  std::stable_sort(near.begin(), near.end(), [&](int a, int b) {
    return d[static_cast<size_t>(a)] < d[static_cast<size_t>(b)];
  });
  if (near.size() > static_cast<size_t>(kIkCollisionRows)) near.resize(kIkCollisionRows);
  // Rows in pair order: a pose nearby keeps the same row for the same pair.
  std::sort(near.begin(), near.end());
  for (int k : near) state_->collision_pairs.push_back(collision_->pairs()[static_cast<size_t>(k)]);
}

double IkSolver::MinPairDistance(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                                 const Eigen::VectorXd& q) {
  if (collision_ == nullptr) return std::numeric_limits<double>::infinity();
  ForwardKinematics(model_, p_WR, R_WR, q, &error_data_);
  const std::vector<double> d = collision_->PairDistances(error_data_);
  return d.empty() ? std::numeric_limits<double>::infinity()
                   : *std::min_element(d.begin(), d.end());
}

void IkSolver::Evaluate(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                        const Eigen::VectorXd& q, const Eigen::Vector3d* p_W_target,
                        const Eigen::Matrix3d* R_W_target, const Eigen::VectorXd* q_reference,
                        Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) {
  if (q.size() != model_.num_q()) ClampToLimits(q);  // throws the size error
  SetFrame(R_WR, p_W_target, R_W_target, q_reference);
  SelectCollisionPairs(R_WR, p_WR, q);
  const int nq = model_.num_q();
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajor J_root(num_residuals_, 3);
  RowMajor J_q(num_residuals_, nq);
  residuals->resize(num_residuals_);
  const double* parameters[2] = {p_WR.data(), q.data()};
  double* jacobians[2] = {J_root.data(), J_q.data()};
  cost_->Evaluate(parameters, residuals->data(), jacobian != nullptr ? jacobians : nullptr);
  if (jacobian != nullptr) {
    jacobian->resize(num_residuals_, 3 + nq);
    jacobian->leftCols(3) = J_root;
    jacobian->rightCols(nq) = J_q;
  }
}

void IkSolver::EvaluateTasks(const Eigen::Matrix3d& R_WR, const double* x,
                             const Eigen::Vector3d* p_W_target, const Eigen::Matrix3d* R_W_target,
                             double* residuals, double* jacobian) {
  SetFrame(R_WR, p_W_target, R_W_target, nullptr);
  state_->collision_pairs.clear();  // the tasks' rows only: no collision work
  const int nq = model_.num_q();
  const int nr = num_residuals_;
  const int nt = num_task_residuals();
  scratch_r_.resize(static_cast<size_t>(nr));
  scratch_J_root_.resize(static_cast<size_t>(nr) * 3);
  scratch_J_q_.resize(static_cast<size_t>(nr) * static_cast<size_t>(nq));
  const double* parameters[2] = {x, x + kRootColumns};
  double* jacobians[2] = {scratch_J_root_.data(), scratch_J_q_.data()};
  cost_->Evaluate(parameters, scratch_r_.data(), jacobian != nullptr ? jacobians : nullptr);
  std::copy_n(scratch_r_.data(), nt, residuals);
  if (jacobian == nullptr) return;
  const int n = kRootColumns + nq;
  for (int r = 0; r < nt; ++r) {
    std::copy_n(&scratch_J_root_[static_cast<size_t>(r) * 3], 3, jacobian + r * n);
    std::copy_n(&scratch_J_q_[static_cast<size_t>(r) * static_cast<size_t>(nq)], nq,
                jacobian + r * n + kRootColumns);
  }
}

IkTaskErrors IkSolver::Errors(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                              const Eigen::VectorXd& q, const Eigen::Vector3d* p_W_target,
                              const Eigen::Matrix3d* R_W_target) {
  RobotData<double>& data = error_data_;
  ForwardKinematics(model_, p_WR, R_WR, q, &data);
  IkTaskErrors e;
  for (size_t i = 0; i < tasks_.size(); ++i) {
    const IkTask& task = tasks_[i];
    const Eigen::Vector3d p = TransformPoint(data.X_WB[static_cast<size_t>(task.body)], task.p_BP);
    e.position_m.push_back((p - p_W_target[i]).norm());
    e.rotation_rad.push_back(RotationAngle(FramePose(model_, data, task.frame).R, R_W_target[i]));
  }
  return e;
}

IkSequence SolveIkSequence(IkSolver* solver, const RetargetTargets& targets, int begin, int end,
                           const Eigen::VectorXd& q_start) {
  const int K = solver->num_tasks();
  if (targets.num_keypoints() != K) {
    throw Error("SolveIkSequence: the targets have " + std::to_string(targets.num_keypoints()) +
                " keypoints, the solver " + std::to_string(K) + " tasks");
  }
  if (begin < 0 || end > targets.frames() || begin > end) {
    throw Error("SolveIkSequence: frames [" + std::to_string(begin) + ", " + std::to_string(end) +
                ") are outside the targets' " + std::to_string(targets.frames()) + " frames");
  }
  if (K == 0 || solver->tasks()[0].body != 0) {
    throw Error("SolveIkSequence: task 0 must be on the root body (it places the root)");
  }
  const RobotModel& model = solver->model();
  const IkOptions& options = solver->options();
  const int n = end - begin;

  IkSequence out;
  out.trajectory.fps = targets.fps();
  out.trajectory.p_WR = Eigen::MatrixXd::Zero(n, 3);
  out.trajectory.R_WR.resize(static_cast<size_t>(n));
  out.trajectory.q = Eigen::MatrixXd::Zero(n, model.num_q());
  out.iterations.assign(static_cast<size_t>(n), 0);
  out.position_error = Eigen::MatrixXd::Zero(n, K);
  out.rotation_error = Eigen::MatrixXd::Zero(n, K);
  if (solver->has_collision()) out.min_pair_distance_m.assign(static_cast<size_t>(n), 0.0);

  Eigen::VectorXd q = solver->ClampToLimits(q_start);
  Eigen::VectorXd q_prev = q;
  Eigen::Vector3d p_WR = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const int t = begin + i;
    const Eigen::Matrix3d& R_WR = targets.root_rotation(t);
    const bool cold = i == 0;
    if (cold) {
      p_WR = targets.position(t, 0) - R_WR * solver->tasks()[0].p_BP;
    }
    const IkFrameResult r =
        solver->Solve(R_WR, targets.positions(t), targets.rotations(t), cold ? nullptr : &q_prev,
                      cold ? options.cold_start_iterations : options.max_iterations, &p_WR, &q);
    if (!r.usable) ++out.unusable_frames;
    out.iterations[static_cast<size_t>(i)] = r.iterations;
    out.trajectory.p_WR.row(i) = p_WR.transpose();
    out.trajectory.R_WR[static_cast<size_t>(i)] = Eigen::Quaterniond(R_WR).normalized();
    out.trajectory.q.row(i) = q.transpose();
    const IkTaskErrors e =
        solver->Errors(R_WR, p_WR, q, targets.positions(t), targets.rotations(t));
    for (int k = 0; k < K; ++k) {
      out.position_error(i, k) = e.position_m[static_cast<size_t>(k)];
      out.rotation_error(i, k) = e.rotation_rad[static_cast<size_t>(k)];
    }
    if (solver->has_collision()) {
      out.min_pair_distance_m[static_cast<size_t>(i)] = solver->MinPairDistance(R_WR, p_WR, q);
    }
    q_prev = q;
  }
  return out;
}

}  // namespace ikeer::retarget
