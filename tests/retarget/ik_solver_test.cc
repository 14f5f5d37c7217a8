// The per-frame Ceres IK: its analytic Jacobian against central differences, its residuals
// against the objective written out independently (Frobenius norms from FK), recovery of
// known robot configurations from targets made by the robot's own FK, and the joint limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/fd_jacobian.h"
#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/keypoint_tasks.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/rotation.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::G1;
using ikeer::testing::G1Map;

using ikeer::testing::SourceDir;
using ::testing::HasSubstr;

// The shipped map's keypoints as IK tasks with its ik_init weights.
std::vector<IkTask> MapTasks() { return IkTasksFromMap(G1Map(), "ik_init"); }

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> a(0.0, max_angle);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  return Eigen::AngleAxisd(a(rng), axis).toRotationMatrix();
}

// Uniform in [lower + margin·range, upper − margin·range] per joint.
Eigen::VectorXd RandomInLimits(std::mt19937_64& rng, double margin) {
  const Eigen::VectorXd lo = G1().model.lower_limits();
  const Eigen::VectorXd hi = G1().model.upper_limits();
  Eigen::VectorXd q(lo.size());
  for (int j = 0; j < q.size(); ++j) {
    const double range = hi(j) - lo(j);
    std::uniform_real_distribution<double> u(lo(j) + margin * range, hi(j) - margin * range);
    q(j) = u(rng);
  }
  return q;
}

struct Targets {
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Matrix3d> R;
};

// Every task's point position and frame orientation at (R_WR, p_WR, q), by the robot's FK.
Targets TargetsFromFk(const std::vector<IkTask>& tasks, const Eigen::Matrix3d& R_WR,
                      const Eigen::Vector3d& p_WR, const Eigen::VectorXd& q) {
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, p_WR, R_WR, q, &data);
  Targets t;
  for (const IkTask& task : tasks) {
    t.p.push_back(TransformPoint(data.X_WB[static_cast<size_t>(task.body)], task.p_BP));
    t.R.push_back(FramePose(G1().model, data, task.frame).R);
  }
  return t;
}

TEST(IkSolverTest, AnalyticJacobianMatchesCentralDifferences) {
  IkOptions options;
  options.regularization = 0.3;
  IkSolver solver(G1().model, MapTasks(), options);
  std::mt19937_64 rng(1234);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R_WR = RandomRotation(rng, 3.0);
    const Eigen::Vector3d p_WR(0.1 * trial, -0.2, 0.8);
    const Eigen::VectorXd q = RandomInLimits(rng, 0.05);
    // Targets elsewhere, so every residual is far from zero (and rotation errors are large).
    const Targets tg =
        TargetsFromFk(solver.tasks(), RandomRotation(rng, 3.0) * R_WR,
                      p_WR + Eigen::Vector3d(0.1, 0.2, -0.1), RandomInLimits(rng, 0.05));
    const Eigen::VectorXd q_ref = RandomInLimits(rng, 0.0);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    solver.Evaluate(R_WR, p_WR, q, tg.p.data(), tg.R.data(), &q_ref, &r, &J);
    ASSERT_EQ(r.size(), solver.num_residuals());
    ASSERT_EQ(J.rows(), r.size());
    ASSERT_EQ(J.cols(), 3 + G1().model.num_q());
    const Eigen::MatrixXd J_fd = testing::CentralDifferenceJacobian(
        [&](const Eigen::Vector3d& p, const Eigen::VectorXd& qq, Eigen::VectorXd* out) {
          solver.Evaluate(R_WR, p, qq, tg.p.data(), tg.R.data(), &q_ref, out, nullptr);
        },
        p_WR, q, 1e-6);
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + J.cwiseAbs().maxCoeff()))
        << "trial " << trial;
  }
}

// ½ Σ r² is the method's objective, computed here from FK with explicit Frobenius norms:
//   Σ w_p ‖p* − p‖² + w_r ‖R* − R‖²_F + w_reg ‖q − q_ref‖²   (times ½, Ceres' convention).
TEST(IkSolverTest, ResidualsAreTheFrobeniusObjective) {
  IkOptions options;
  options.regularization = 0.7;
  IkSolver solver(G1().model, MapTasks(), options);
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R_WR = RandomRotation(rng, 3.1);
    const Eigen::Vector3d p_WR(0.0, 0.3, 0.7);
    const Eigen::VectorXd q = RandomInLimits(rng, 0.0);
    // Target rotations up to 179 degrees away: the quaternion form must stay exact there.
    Targets tg = TargetsFromFk(solver.tasks(), R_WR, p_WR, RandomInLimits(rng, 0.0));
    for (Eigen::Matrix3d& R : tg.R) R = RandomRotation(rng, 3.12) * R;
    const Eigen::VectorXd q_ref = RandomInLimits(rng, 0.0);
    Eigen::VectorXd r;
    solver.Evaluate(R_WR, p_WR, q, tg.p.data(), tg.R.data(), &q_ref, &r, nullptr);

    const Targets now = TargetsFromFk(solver.tasks(), R_WR, p_WR, q);
    double objective = options.regularization * (q - q_ref).squaredNorm();
    for (size_t i = 0; i < solver.tasks().size(); ++i) {
      objective += solver.tasks()[i].position_weight * (tg.p[i] - now.p[i]).squaredNorm();
      objective += solver.tasks()[i].rotation_weight * (tg.R[i] - now.R[i]).squaredNorm();
    }
    EXPECT_NEAR(r.squaredNorm(), objective, 1e-10 * objective) << "trial " << trial;
  }
}

// Targets from the robot's own FK at a random in-limit pose, solved from a different start:
// the solver finds a pose that meets every target to well under a millimetre.
TEST(IkSolverTest, RecoversAKnownConfiguration) {
  IkOptions options;
  options.regularization = 0.0;
  IkSolver solver(G1().model, MapTasks(), options);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> perturb(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R_WR = RandomRotation(rng, 0.5);
    const Eigen::Vector3d p_WR_true(0.2, -0.1, 0.75);
    const Eigen::VectorXd q_true = RandomInLimits(rng, 0.02);
    const Targets tg = TargetsFromFk(solver.tasks(), R_WR, p_WR_true, q_true);

    Eigen::VectorXd q = q_true;
    for (int j = 0; j < q.size(); ++j) q(j) += perturb(rng);
    Eigen::Vector3d p_WR = p_WR_true + Eigen::Vector3d(0.05, -0.04, 0.03);
    const IkFrameResult result =
        solver.Solve(R_WR, tg.p.data(), tg.R.data(), nullptr, 200, &p_WR, &q);
    EXPECT_TRUE(result.usable);
    const IkTaskErrors e = solver.Errors(R_WR, p_WR, q, tg.p.data(), tg.R.data());
    for (size_t i = 0; i < e.position_m.size(); ++i) {
      EXPECT_LT(e.position_m[i], 1e-3) << "trial " << trial << " task " << solver.tasks()[i].name;
      EXPECT_LT(e.rotation_rad[i], 1e-3) << "trial " << trial << " task " << solver.tasks()[i].name;
    }
    EXPECT_LT((p_WR - p_WR_true).norm(), 1e-3) << "trial " << trial;
  }
}

// Targets from poses far outside the limits (and a start outside them too): the solution never
// leaves [lower, upper], and it does press against the limits the targets violate.
TEST(IkSolverTest, NeverViolatesJointLimits) {
  IkSolver solver(G1().model, MapTasks(), IkOptions{});
  const Eigen::VectorXd lo = G1().model.lower_limits();
  const Eigen::VectorXd hi = G1().model.upper_limits();
  std::mt19937_64 rng(31);
  int at_bound = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q_wild(lo.size());
    for (int j = 0; j < q_wild.size(); ++j) {
      std::uniform_real_distribution<double> u(lo(j) - 1.5, hi(j) + 1.5);
      q_wild(j) = u(rng);
    }
    const Eigen::Matrix3d R_WR = RandomRotation(rng, 1.0);
    const Targets tg = TargetsFromFk(solver.tasks(), R_WR, Eigen::Vector3d(0, 0, 0.8), q_wild);
    Eigen::VectorXd q = q_wild;  // an infeasible start is clamped first
    Eigen::Vector3d p_WR(0, 0, 0.8);
    const Eigen::VectorXd q_prev = solver.ClampToLimits(q_wild);
    solver.Solve(R_WR, tg.p.data(), tg.R.data(), &q_prev, 50, &p_WR, &q);
    for (int j = 0; j < q.size(); ++j) {
      EXPECT_GE(q(j), lo(j)) << G1().model.joint(j).name;
      EXPECT_LE(q(j), hi(j)) << G1().model.joint(j).name;
      if (q(j) == lo(j) || q(j) == hi(j)) ++at_bound;
    }
  }
  EXPECT_GT(at_bound, 20);  // the bounds were active, not merely unreached
}

TEST(IkSolverTest, RejectsBadTasksAndSizes) {
  std::vector<IkTask> tasks = MapTasks();
  tasks[3].body = 999;
  try {
    IkSolver solver(G1().model, tasks, IkOptions{});
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(tasks[3].name));
  }
  tasks = MapTasks();
  tasks[2].rotation_weight = -1.0;
  EXPECT_THROW(IkSolver(G1().model, tasks, IkOptions{}), Error);

  IkSolver solver(G1().model, MapTasks(), IkOptions{});
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);
  Eigen::Vector3d p_WR = Eigen::Vector3d::Zero();
  const Targets tg = TargetsFromFk(solver.tasks(), Eigen::Matrix3d::Identity(), p_WR,
                                   Eigen::VectorXd::Zero(G1().model.num_q()));
  EXPECT_THROW(
      solver.Solve(Eigen::Matrix3d::Identity(), tg.p.data(), tg.R.data(), nullptr, 5, &p_WR, &q),
      Error);
}

// Tasks with zero weight add no residual rows; weights are what the solver uses.
TEST(IkSolverTest, ZeroWeightTasksHaveNoRows) {
  std::vector<IkTask> tasks = MapTasks();
  int rows = G1().model.num_q();
  for (const IkTask& t : tasks)
    rows += (t.position_weight > 0 ? 3 : 0) + (t.rotation_weight > 0 ? 3 : 0);
  IkSolver solver(G1().model, tasks, IkOptions{});
  EXPECT_EQ(solver.num_residuals(), rows);
  for (IkTask& t : tasks) t.rotation_weight = 0.0;
  IkSolver positions_only(G1().model, tasks, IkOptions{});
  int position_rows = 0;
  for (const IkTask& t : tasks) position_rows += t.position_weight > 0 ? 3 : 0;
  EXPECT_EQ(positions_only.num_residuals(), G1().model.num_q() + position_rows);
}

}  // namespace
}  // namespace ikeer::retarget
