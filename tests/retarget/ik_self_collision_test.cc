// The per-frame IK's self-collision rows (retarget/ik_solver.h): their residuals against the
// collision model's own pair distances, their analytic Jacobian against central differences,
// and what they are for: a wrist target that puts the G1's hand inside its hip ends with the
// hand just beside the hip, while the same solve without them leaves it inside.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/fd_jacobian.h"
#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/keypoint_tasks.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::G1;
using ikeer::testing::G1Map;

using ikeer::testing::SourceDir;
using ::testing::HasSubstr;

const CollisionModel& Capsules() {
  static const CollisionModel* c =
      new CollisionModel(CollisionModel::Load(G1().collision_path, G1().model));
  return *c;
}

struct Targets {
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Matrix3d> R;
};

Targets TargetsFromFk(const std::vector<IkTask>& tasks, const Eigen::Vector3d& p_WR,
                      const Eigen::VectorXd& q) {
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, p_WR, Eigen::Matrix3d::Identity(), q, &data);
  Targets t;
  for (const IkTask& task : tasks) {
    t.p.push_back(TransformPoint(data.X_WB[static_cast<size_t>(task.body)], task.p_BP));
    t.R.push_back(FramePose(G1().model, data, task.frame).R);
  }
  return t;
}

double MinDistance(const Eigen::Vector3d& p_WR, const Eigen::VectorXd& q) {
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, p_WR, Eigen::Matrix3d::Identity(), q, &data);
  const std::vector<double> d = Capsules().PairDistances(data);
  return *std::min_element(d.begin(), d.end());
}

// A pose with the left arm (seeded samples) placing the hand `lo`..`hi` m inside the hip or
// thigh, the rest of the body at zero.
Eigen::VectorXd HandInHip(double lo, double hi, unsigned seed) {
  const RobotModel& model = G1().model;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 200000; ++trial) {
    for (const char* name : {"left_shoulder_pitch_joint", "left_shoulder_roll_joint",
                             "left_shoulder_yaw_joint", "left_elbow_joint"}) {
      const int j = model.JointIndex(name);
      std::uniform_real_distribution<double> u(model.joint(j).lower, model.joint(j).upper);
      q(j) = u(rng);
    }
    const double depth = -MinDistance(Eigen::Vector3d(0, 0, 0.8), q);
    if (depth > lo && depth < hi) return q;
  }
  ADD_FAILURE() << "no pose with the hand " << lo << ".." << hi << " m inside the hip";
  return q;
}

IkOptions WithCollision(double weight) {
  IkOptions o;
  o.self_collision_weight = weight;
  return o;
}

TEST(IkSelfCollisionTest, RowsAreTheHingeOfTheModelsPairDistances) {
  const double w = 1e4, m = WithCollision(1.0).self_collision_margin_m;
  IkSolver solver(G1().model, IkTasksFromMap(G1Map(), "ik_init"), WithCollision(w), &Capsules());
  ASSERT_TRUE(solver.has_collision());
  const int nt = solver.num_task_residuals(), nq = G1().model.num_q();
  ASSERT_EQ(solver.num_residuals(), nt + nq + kIkCollisionRows);
  const Eigen::Vector3d p_WR(0, 0, 0.8);
  const Eigen::VectorXd q = HandInHip(0.02, 0.04, 3);
  const Targets tg = TargetsFromFk(solver.tasks(), p_WR, q);
  Eigen::VectorXd r;
  solver.Evaluate(Eigen::Matrix3d::Identity(), p_WR, q, tg.p.data(), tg.R.data(), nullptr, &r,
                  nullptr);
  // The independent figure: every pair's distance from the collision model; the hinge of the
  // kIkCollisionRows closest pairs within reach must be exactly the rows (in some order).
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, p_WR, Eigen::Matrix3d::Identity(), q, &data);
  std::vector<double> d = Capsules().PairDistances(data);
  std::sort(d.begin(), d.end());
  std::vector<double> expected, rows;
  for (int k = 0; k < kIkCollisionRows; ++k) {
    expected.push_back(std::sqrt(w) * std::max(0.0, m - d[static_cast<size_t>(k)]));
    rows.push_back(r(nt + nq + k));
  }
  std::sort(expected.begin(), expected.end());
  std::sort(rows.begin(), rows.end());
  for (int k = 0; k < kIkCollisionRows; ++k) {
    EXPECT_NEAR(rows[static_cast<size_t>(k)], expected[static_cast<size_t>(k)], 1e-9) << k;
  }
  EXPECT_GT(rows.back(), std::sqrt(w) * (m + 0.02) - 1e-9) << "the hand's row is not there";
}

TEST(IkSelfCollisionTest, AnalyticJacobianMatchesCentralDifferences) {
  IkSolver solver(G1().model, IkTasksFromMap(G1Map(), "ik_init"), WithCollision(1e4), &Capsules());
  const int nt = solver.num_task_residuals(), nq = G1().model.num_q();
  const int first = nt + nq;
  for (unsigned seed : {5u, 6u, 7u}) {
    const Eigen::Vector3d p_WR(0.1, -0.05, 0.8);
    const Eigen::VectorXd q = HandInHip(0.005, 0.05, seed);
    const Targets tg = TargetsFromFk(solver.tasks(), p_WR, q);
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    solver.Evaluate(I, p_WR, q, tg.p.data(), tg.R.data(), nullptr, &r, &J);
    ASSERT_GT(r.tail(kIkCollisionRows).maxCoeff(), 0.0) << "no active collision row";
    const Eigen::MatrixXd J_fd = testing::CentralDifferenceJacobian(
        [&](const Eigen::Vector3d& p, const Eigen::VectorXd& qq, Eigen::VectorXd* out) {
          solver.Evaluate(I, p, qq, tg.p.data(), tg.R.data(), nullptr, out, nullptr);
        },
        p_WR, q, 1e-7);
    for (int c = 0; c < 3 + nq; ++c) {
      for (int k = first; k < first + kIkCollisionRows; ++k) {
        const double fd = J_fd(k, c);
        EXPECT_NEAR(J(k, c), fd, 1e-4 * (1.0 + std::abs(fd)))
            << "seed " << seed << " row " << k - first << " column " << c;
      }
    }
  }
}

// The wrist (and every other keypoint) targets the pose with the hand 2-4 cm inside the hip:
// tracking alone reproduces it; with the collision rows the hand ends just outside, at about
// the margin (a hinge at weight 1e4 against the wrist's 100 gives up a few mm of it).
TEST(IkSelfCollisionTest, AHandTargetInsideTheHipEndsBesideIt) {
  const Eigen::Vector3d p_WR(0, 0, 0.8);
  const Eigen::VectorXd q_target = HandInHip(0.02, 0.04, 11);
  const std::vector<IkTask> tasks = IkTasksFromMap(G1Map(), "ik_init");
  const Targets tg = TargetsFromFk(tasks, p_WR, q_target);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const auto solve = [&](const IkOptions& options) {
    IkSolver solver(G1().model, tasks, options, &Capsules());
    Eigen::Vector3d p = p_WR;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(G1().model.num_q());
    solver.Solve(I, tg.p.data(), tg.R.data(), nullptr, 200, &p, &q);
    return MinDistance(p, q);
  };
  const double without = solve(IkOptions{});
  const IkOptions with = WithCollision(1e4);
  const double beside = solve(with);
  std::printf("hand-hip distance: %.4f m without, %.4f m with the collision rows\n", without,
              beside);
  EXPECT_LT(without, -0.015) << "tracking alone should put the hand inside the hip";
  EXPECT_GT(beside, with.self_collision_margin_m - 0.005);
  EXPECT_LT(beside, with.self_collision_margin_m + 0.02) << "the hand should stay near its target";
}

TEST(IkSelfCollisionTest, AWeightNeedsACollisionModel) {
  try {
    IkSolver solver(G1().model, IkTasksFromMap(G1Map(), "ik_init"), WithCollision(1.0), nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("collision model"));
  }
  // Weight 0: no rows, whatever the model.
  IkSolver off(G1().model, IkTasksFromMap(G1Map(), "ik_init"), IkOptions{}, &Capsules());
  EXPECT_FALSE(off.has_collision());
  EXPECT_EQ(off.num_residuals(), off.num_task_residuals() + G1().model.num_q());
}

}  // namespace
}  // namespace ikeer::retarget
