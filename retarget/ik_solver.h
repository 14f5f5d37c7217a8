// Per-frame inverse kinematics of a floating-base robot with Ceres: the root position and the
// joints that best place a set of robot points and orient a set of robot frames,
//
//   min_{p_WR, q}  Σ_i w_i^p ‖p_i* − p_i(p_WR, q)‖²  +  w_i^r ‖R_i* − R_i(q)‖²_F
//                  + w_reg ‖q − q_ref‖²  +  w_c Σ_pairs max(0, m − d_ab(p_WR, q))²,
//                                               lower ≤ q ≤ upper   (URDF limits),
//
// with the root orientation R_WR given (retargeting inherits it from the human). The costs use
// the robot model's analytic Jacobians (robot_kinematics.h): one FK pass per evaluation, no
// autodiff. The regulariser pulls toward a reference (the previous frame) so redundant or
// unreachable directions stay put instead of drifting; a cold start has none.
//
//   IkSolver solver(model, tasks, IkOptions{});   // one per thread: owns a ceres::Problem
//   Eigen::Vector3d p_WR = ...;  Eigen::VectorXd q = ...;         // start (clamped to limits)
//   solver.Solve(R_WR, targets.positions(t), targets.rotations(t), &q_prev, 10, &p_WR, &q);
//
//   IkSequence run = SolveIkSequence(&solver, targets, 0, targets.frames(), q_start);
//
// Residuals: 3 per position task, √w (p − p*); 3 per rotation task, √w · 2√2 · v with (w_e, v)
// the unit quaternion (w_e >= 0) of the error rotation R R*ᵀ — its square is 8 sin²(θ/2), which
// is exactly ‖R − R*‖²_F, with a third of the rows of vec(R − R*); and num_q regularisation
// rows; and, with a collision model, kIkCollisionRows self-collision rows. Tasks with weight 0
// contribute no rows. Derivatives, for joint j with world axis a_j and origin o_j on the task's
// path:
//   ∂p/∂q_j = a_j × (p − o_j),  ∂p/∂p_WR = I,  ∂(2√2 v)/∂q_j = √2 (w_e a_j − v × a_j).
//
// Self-collision (the cheap version of the refinement's `self_collision` loss): a hinge
// √w_c · max(0, m − d) on the signed distance d of a capsule pair (retarget/collision_model.h),
// ∂d = nᵀ (J_a(c_a) − J_b(c_b)). Which pairs: at most kIkCollisionRows, the closest of those
// nearer than m + activation at the frame's start (the previous frame's solution), chosen once
// per frame so a far pair costs one distance, not a Jacobian (and chosen again at the solution,
// and the solve continued, when a pair without a row ended inside the margin). A frame
// therefore cannot pull a hand through a hip it started beside: the hand slides around it.
//
// Thread safety: not thread-safe (the Problem and the FK workspace are mutable members); build
// one solver per worker thread. Deterministic: single-threaded Ceres, fixed options.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"

namespace ceres {
class CostFunction;
class Problem;
}  // namespace ceres

namespace ikeer::retarget {

class CollisionModel;
class RetargetTargets;

// Self-collision rows of a solver built with a collision model (unused rows are 0).
inline constexpr int kIkCollisionRows = 24;

// One tracked robot point and frame (a keypoint).
struct IkTask {
  std::string name;                                // for messages and reports
  int body = 0;                                    // body carrying the point
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();  // the point, in that body's frame
  int frame = 0;                                   // model frame whose orientation is tracked
  double position_weight = 0.0;
  double rotation_weight = 0.0;
};

struct IkOptions {
  int max_iterations = 10;         // per warm-started frame
  int cold_start_iterations = 60;  // the first frame of a run (no previous frame to start from)
  double regularization = 1e-3;    // w_reg (per rad²) toward the previous frame; 0 when cold
  // DENSE_NORMAL_CHOLESKY when false (faster on these tall, well-conditioned systems).
  bool dense_qr = false;
  // Ceres' convergence tests (relative cost change, gradient max-norm, relative step).
  double function_tolerance = 1e-8;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // Self-collision hinge (only with a collision model): weight w_c (per m²; 0 = off), margin m
  // (the surfaces are held this far apart) and activation (pairs nearer than m + this at the
  // frame's start get a row; a hand moves up to ~10 cm per frame at 30 fps in a fast swing).
  double self_collision_weight = 0.0;
  double self_collision_margin_m = 0.02;
  double self_collision_activation_m = 0.1;
};

struct IkFrameResult {
  int iterations = 0;  // Ceres steps taken (successful + unsuccessful)
  double cost = 0.0;   // ½ Σ residual², Ceres' convention
  bool usable = true;  // Ceres returned a usable solution
};

// Per-task errors of one frame.
struct IkTaskErrors {
  std::vector<double> position_m;    // ‖p* − p‖ per task
  std::vector<double> rotation_rad;  // geodesic angle between R* and R per task
};

class IkSolver {
 public:
  // `model` (and `collision`, when given) must outlive the solver. Throws Error for a task on a
  // body or frame the model lacks, or with negative / non-finite weights, naming the task, and
  // for a positive self_collision_weight without a collision model.
  IkSolver(const RobotModel& model, std::vector<IkTask> tasks, const IkOptions& options,
           const CollisionModel* collision = nullptr);
  ~IkSolver();
  IkSolver(const IkSolver&) = delete;
  IkSolver& operator=(const IkSolver&) = delete;

  const RobotModel& model() const { return model_; }
  const std::vector<IkTask>& tasks() const { return tasks_; }
  const IkOptions& options() const { return options_; }
  int num_tasks() const { return static_cast<int>(tasks_.size()); }
  int num_residuals() const { return num_residuals_; }
  // Whether the solver keeps capsule pairs apart (a collision model and a positive weight).
  bool has_collision() const { return collision_ != nullptr; }

  // Solves one frame. p_WR and q hold the start on input (q is clamped into the limits first)
  // and the solution on output. p_W_target / R_W_target: num_tasks() entries each (entries of
  // tasks with weight 0 are not read). q_reference: the regulariser's reference, or null for
  // none. Throws Error when q has the wrong size.
  IkFrameResult Solve(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d* p_W_target,
                      const Eigen::Matrix3d* R_W_target, const Eigen::VectorXd* q_reference,
                      int max_iterations, Eigen::Vector3d* p_WR, Eigen::VectorXd* q);

  // The smallest capsule-pair signed distance at a pose (m; +inf without a collision model).
  double MinPairDistance(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                         const Eigen::VectorXd& q);

  // Errors of every task (whatever its weight) at the pose (R_WR, p_WR, q).
  IkTaskErrors Errors(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                      const Eigen::VectorXd& q, const Eigen::Vector3d* p_W_target,
                      const Eigen::Matrix3d* R_W_target);

  // The residuals and their Jacobian (num_residuals() x (3 + num_q): the p_WR columns, then q)
  // at a pose, exactly as the solver sees them; for diagnostics and tests. Arguments as Solve.
  void Evaluate(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR, const Eigen::VectorXd& q,
                const Eigen::Vector3d* p_W_target, const Eigen::Matrix3d* R_W_target,
                const Eigen::VectorXd* q_reference, Eigen::VectorXd* residuals,
                Eigen::MatrixXd* jacobian);

  // Rows of the tasks alone (the first num_task_residuals() rows of Evaluate, without the
  // regulariser's num_q rows) at x = [p_WR (3), q (num_q)], written into caller buffers:
  // residuals (num_task_residuals()), jacobian (row-major num_task_residuals() x (3 + num_q),
  // or null). No allocation: the refinement's keypoint loss calls it per frame and iteration.
  int num_task_residuals() const { return num_residuals_ - model_.num_q() - collision_rows_; }
  void EvaluateTasks(const Eigen::Matrix3d& R_WR, const double* x,
                     const Eigen::Vector3d* p_W_target, const Eigen::Matrix3d* R_W_target,
                     double* residuals, double* jacobian);

  // The q closest to `q` inside the joint limits.
  Eigen::VectorXd ClampToLimits(const Eigen::VectorXd& q) const;

  struct FrameState;  // the current frame's targets, read by the cost (ik_solver.cc)

 private:
  void SetFrame(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d* p_W_target,
                const Eigen::Matrix3d* R_W_target, const Eigen::VectorXd* q_reference);
  // Chooses the frame's collision pairs at the pose (R_WR, p_WR, q).
  void SelectCollisionPairs(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                            const Eigen::VectorXd& q);
  // Whether a pair without a row is inside the margin at the pose.
  bool MissedCollisionPair(const Eigen::Matrix3d& R_WR, const Eigen::Vector3d& p_WR,
                           const Eigen::VectorXd& q);

  const RobotModel& model_;
  std::vector<IkTask> tasks_;
  IkOptions options_;
  const CollisionModel* collision_ = nullptr;  // null or weight 0: no collision rows
  int collision_rows_ = 0;
  int num_residuals_ = 0;
  // EvaluateTasks' scratch (row-major blocks as the cost writes them).
  std::vector<double> scratch_r_, scratch_J_root_, scratch_J_q_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
  std::unique_ptr<FrameState> state_;
  RobotData<double> error_data_;  // FK workspace of Errors()
  std::vector<double> root_;      // parameter block 0: p_WR (3)
  std::vector<double> q_;         // parameter block 1: q (num_q)
  std::unique_ptr<ceres::Problem> problem_;
  const ceres::CostFunction* cost_ = nullptr;  // owned by problem_
};

// A solved run of frames.
struct IkSequence {
  RobotTrajectory trajectory;      // fps, p_WR, R_WR, q (contacts left empty)
  std::vector<int> iterations;     // per frame
  Eigen::MatrixXd position_error;  // (frames, tasks) m
  Eigen::MatrixXd rotation_error;  // (frames, tasks) rad
  int unusable_frames = 0;         // frames where Ceres reported no usable solution
  // Per frame, the smallest capsule-pair signed distance (m, < 0: links interpenetrate); empty
  // when the solver has no collision term.
  std::vector<double> min_pair_distance_m;
};

// Solves frames [begin, end) of `targets` in order (tasks in keypoint order, one per keypoint):
// the first frame cold from q_start (clamped) with the root placed on task 0's target (task 0
// must be on the root body), without regularisation and with cold_start_iterations; every
// later frame warm-started from, and regularised toward, the previous solution.
IkSequence SolveIkSequence(IkSolver* solver, const RetargetTargets& targets, int begin, int end,
                           const Eigen::VectorXd& q_start);

}  // namespace ikeer::retarget
