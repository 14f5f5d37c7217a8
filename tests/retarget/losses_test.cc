// The refinement losses: every built-in loss's analytic Jacobian against central differences,
// the NCC residual identity Σ r² = 2T (1 − NCC) (numpy as the independent NCC oracle),
// registry behaviour, and the windowing of the refinement solver. Solves with the losses (the
// hand off the thigh, the ZMP back over the feet): loss_refinement_test.cc.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <sstream>

#include "common/loss_fixture.h"
#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "retarget/collision_model.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/energy_ncc.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/metrics/upper_body_energy.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_trajectory.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/energy_envelope.h"
#include "retarget/stages/refine_solver.h"

namespace ikeer::retarget {
namespace {

using loss_testing::Fixture;
using loss_testing::WorstJacobianError;

class LossJacobianTest : public ::testing::TestWithParam<std::string> {};

// A built-in loss with its default parameters, its residual blocks added (weight 2.5) to a
// problem over the fixture's window.
struct BuiltLoss {
  Fixture f;
  std::unique_ptr<Loss> loss;
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> added;

  explicit BuiltLoss(const std::string& name) {
    LossRegistry registry;
    RegisterBuiltinLosses(&registry);
    const LossInfo* info = registry.Find(name);
    if (info == nullptr) return;
    loss = info->create(curation::DefaultParams(info->params));
    loss->Bind(f.robot, f.map);
    LossContext ctx = f.Context(&problem, &added);
    loss->AddResiduals(ctx, 2.5);
  }
};

TEST_P(LossJacobianTest, AnalyticMatchesCentralDifferences) {
  BuiltLoss b(GetParam());
  ASSERT_NE(b.loss, nullptr) << GetParam();
  ceres::Problem& problem = b.problem;
  const std::vector<ceres::ResidualBlockId>& added = b.added;
  ASSERT_FALSE(added.empty()) << GetParam() << " added no residual blocks";
  int checked = 0;
  EXPECT_LT(WorstJacobianError(&problem, added, &checked), 1e-4) << GetParam();
  EXPECT_EQ(checked, static_cast<int>(added.size()));
}

// The span masks are right: a residual block does not change when any coordinate outside the
// spans it was given to Ceres with is perturbed (a block that left out a span its residual
// depends on would make the solver blind to that dependence).
TEST_P(LossJacobianTest, ResidualsDependOnlyOnTheirBlocks) {
  BuiltLoss b(GetParam());
  ASSERT_NE(b.loss, nullptr) << GetParam();
  ceres::Problem& problem = b.problem;
  const std::vector<ceres::ResidualBlockId>& added = b.added;
  ASSERT_FALSE(added.empty());
  int outside_checked = 0;
  for (ceres::ResidualBlockId id : added) {
    const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
    std::vector<double*> params;
    problem.GetParameterBlocksForResidualBlock(id, &params);
    std::set<const double*> covered;
    for (size_t b = 0; b < params.size(); ++b) {
      for (int c = 0; c < cost->parameter_block_sizes()[b]; ++c) covered.insert(params[b] + c);
    }
    std::vector<double> r0(static_cast<size_t>(cost->num_residuals())), r1(r0);
    ASSERT_TRUE(cost->Evaluate(params.data(), r0.data(), nullptr));
    for (double& v : b.f.x) {
      if (covered.count(&v) > 0) continue;
      const double keep = v;
      v = keep + 0.05;
      ASSERT_TRUE(cost->Evaluate(params.data(), r1.data(), nullptr));
      v = keep;
      for (size_t i = 0; i < r0.size(); ++i) ASSERT_EQ(r0[i], r1[i]) << GetParam();
      ++outside_checked;
    }
  }
  // Per-span losses leave most of every frame outside their blocks; frame losses with masks
  // leave out the spans that cannot move their points.
  if (std::string(GetParam()) != "keypoints") {
    EXPECT_GT(outside_checked, 0) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(Builtins, LossJacobianTest,
                         ::testing::Values("keypoints", "energy_envelope", "joint_limits",
                                           "joint_velocity", "foot_contact", "skating",
                                           "smoothness", "self_collision", "zmp"));

// foot_contact weighs each frame's sole heights by the targets' ramped contact weight: the
// residual of sole point p at frame t is √(weight · w(t, side)) · z, z from the robot's FK (not
// the loss's FrameKinematics); a foot with w = 0 (off contact) gets the swing clearance hinge
// √weight · min(0, z − 0.005) instead.
TEST(FootContact, ResidualsFollowTheRampedContactWeight) {
  Fixture f;
  f.targets.contact_weights.resize(f.T, 2);
  for (int t = 0; t < f.T; ++t) {
    f.targets.contact_weights(t, 0) = static_cast<double>(t) / (f.T - 1);  // 0 -> 1
    f.targets.contact_weights(t, 1) = 0.5;
  }
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  const LossInfo* info = registry.Find("foot_contact");
  ASSERT_NE(info, nullptr);
  std::unique_ptr<Loss> loss = info->create(curation::DefaultParams(info->params));
  loss->Bind(f.robot, f.map);
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> added;
  LossContext ctx = f.Context(&problem, &added);
  const double weight = 2.5;
  loss->AddResiduals(ctx, weight);
  ASSERT_EQ(added.size(), static_cast<size_t>(f.T));  // the right foot counts on every frame

  std::array<std::vector<int>, 2> sole;  // robot.yaml contact points per side
  for (const FootDescription& foot : f.robot.feet) {
    sole[foot.name == "left" ? 0 : 1] = foot.contact_points;
  }
  const int nq = f.robot.model.num_q();
  for (ceres::ResidualBlockId id : added) {
    std::vector<double*> params;
    problem.GetParameterBlocksForResidualBlock(id, &params);
    const int t = static_cast<int>((params[0] - f.x.data()) / ctx.block_size);
    const double* xt = params[0];
    RobotData<double> data(f.robot.model);
    ForwardKinematics(f.robot.model, Eigen::Vector3d(xt[0], xt[1], xt[2]), f.R[t],
                      Eigen::Map<const Eigen::VectorXd>(xt + 3, nq).eval(), &data);
    std::vector<double> expected;
    for (int side = 0; side < 2; ++side) {
      const double w = f.targets.contact_weights(t, side);
      for (int p : sole[static_cast<size_t>(side)]) {
        const RobotModel::Point& point = f.robot.model.point(p);
        const double z = TransformPoint(data.X_WB[static_cast<size_t>(point.body)], point.p_BP).z();
        // Off contact: the swing clearance hinge (default 5 mm), zero once the point is higher.
        expected.push_back(w > 0.0 ? std::sqrt(weight * w) * z
                                   : std::sqrt(weight) * std::min(0.0, z - 0.005));
      }
    }
    const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
    ASSERT_EQ(cost->num_residuals(), static_cast<int>(expected.size())) << "frame " << t;
    std::vector<double> r(expected.size());
    ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), nullptr));
    for (size_t k = 0; k < r.size(); ++k) EXPECT_NEAR(r[k], expected[k], 1e-9) << "frame " << t;
  }
}

TEST(EnergyEnvelope, ResidualsAtTheIterateGiveTwoTTimesOneMinusNcc) {
  Fixture f;
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  const LossInfo* info = registry.Find("energy_envelope");
  auto loss = info->create(curation::DefaultParams(info->params));
  loss->Bind(f.robot, f.map);
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> added;
  LossContext ctx = f.Context(&problem, &added);
  loss->AddResiduals(ctx, 1.0);
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = added;
  std::vector<double> r;
  problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
  double sum_sq = 0.0;
  for (double v : r) sum_sq += v * v;

  // Independent NCC: numpy on E_m (from the same FK signal) and E_a of the interior frames.
  std::vector<BodyPoint> pts;
  for (const char* n : {"torso", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder",
                        "right_elbow", "right_wrist"}) {
    const Keypoint& k = f.map.keypoint(f.map.KeypointIndex(n));
    pts.push_back({k.body, k.p_BP});
  }
  RobotTrajectory traj;
  const int nq = f.robot.model.num_q();
  traj.p_WR.resize(f.T, 3);
  traj.q.resize(f.T, nq);
  for (int t = 0; t < f.T; ++t) {
    const double* xt = &f.x[static_cast<size_t>(t * (3 + nq))];
    for (int a = 0; a < 3; ++a) traj.p_WR(t, a) = xt[a];
    for (int j = 0; j < nq; ++j) traj.q(t, j) = xt[3 + j];
    traj.R_WR.push_back(Eigen::Quaterniond(f.R[static_cast<size_t>(t)]));
  }
  const Eigen::MatrixXd m = PointSignal(f.robot.model, pts, traj);
  std::ostringstream py;
  py.precision(17);
  py << "import numpy as np\nm=np.array([";
  for (int t = 0; t < m.rows(); ++t) {
    py << "[";
    for (int c = 0; c < m.cols(); ++c) py << m(t, c) << ",";
    py << "],";
  }
  py << "])\na=np.array([";
  for (int t = 0; t < f.T; ++t) py << f.energy(t) << ",";
  py << "])\ne=np.linalg.norm((m[2:]-m[:-2])*15.0,axis=1)\naa=a[1:-1]\n"
        "z=lambda v:(v-v.mean())/v.std()\nprint(repr(float(np.mean(z(e)*z(aa)))))\n";
  const auto res = testing::RunPython(py.str());
  ASSERT_EQ(res.exit_code, 0) << res.output;
  const double ncc = std::stod(res.output);
  const int n = f.T - 2;
  EXPECT_NEAR(sum_sq, 2.0 * n * (1.0 - ncc), 1e-9 * n);
  const Eigen::VectorXd e_m = InteriorMotionEnergy(m, 30.0);
  const Eigen::VectorXd e_a = f.energy.segment(1, n);
  EXPECT_NEAR(Ncc(e_m, e_a), ncc, 1e-12);
}

// E_m is pelvis-relative: a robot that holds its pose while its root shakes (1 cm jitter per
// frame, the kind the refinement added at contact flips) has no motion energy, in the loss's
// signal (PointSignal) and in the metric's (UpperBodySignal) alike.
TEST(EnergyEnvelope, RootShakeIsNoMotionEnergy) {
  Fixture f;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  const int nq = f.robot.model.num_q();
  RobotTrajectory traj;
  traj.p_WR.resize(f.T, 3);
  traj.q = Eigen::MatrixXd::Zero(f.T, nq);
  for (int t = 0; t < f.T; ++t) {
    traj.p_WR.row(t) << u(rng), u(rng), 0.75 + u(rng);
    traj.q.row(t) = f.map.calibration_q().transpose();
    traj.R_WR.push_back(Eigen::Quaterniond::Identity());
  }
  std::vector<BodyPoint> pts;
  const MetricPointSets& sets = f.map.metrics();
  for (int k : sets.energy) pts.push_back({f.map.keypoint(k).body, f.map.keypoint(k).p_BP});
  const Eigen::MatrixXd m = PointSignal(f.robot.model, pts, traj);
  const Eigen::MatrixXd m_metric = UpperBodySignal(f.robot.model, f.map, sets, traj);
  ASSERT_EQ(m.cols(), m_metric.cols());
  for (int t = 1; t < f.T; ++t) {
    EXPECT_LT((m.row(t) - m.row(0)).norm(), 1e-12);
    EXPECT_LT((m_metric.row(t) - m_metric.row(0)).norm(), 1e-12);
  }
  EXPECT_LT(InteriorMotionEnergy(m, 30.0).norm(), 1e-9);
  // And moving a wrist does count: the signal is not constant by construction.
  traj.q(4, f.robot.model.JointIndex("left_elbow_joint")) += 0.3;
  EXPECT_GT((PointSignal(f.robot.model, pts, traj).row(4) - m.row(4)).norm(), 0.01);
}

// self_collision's residuals are the hinge margin − d of the collision model's own pair
// distances (retarget::CollisionModel::PairDistances, an independent computation).
TEST(SelfCollision, ResidualsAreTheHingeOfTheModelsPairDistances) {
  BuiltLoss b("self_collision");
  ASSERT_NE(b.loss, nullptr);
  const retarget::CollisionModel collision =
      retarget::CollisionModel::Load(b.f.robot.collision_path, b.f.robot.model);
  RobotData<double> data(b.f.robot.model);
  const int n = 3 + b.f.robot.model.num_q();
  // Expected Σ r² per frame over the pairs closer than the margin (0.01 m, weight 2.5).
  double expected = 0.0;
  int pairs_in_reach = 0;
  for (int t = 0; t < b.f.T; ++t) {
    const double* x = &b.f.x[static_cast<size_t>(t * n)];
    ForwardKinematics(b.f.robot.model, Eigen::Map<const Eigen::Vector3d>(x),
                      b.f.R[static_cast<size_t>(t)],
                      Eigen::Map<const Eigen::VectorXd>(x + 3, n - 3), &data);
    for (double d : collision.PairDistances(data)) {
      if (d < 0.01 + 0.03) ++pairs_in_reach;
      if (d < 0.01) expected += 2.5 * (0.01 - d) * (0.01 - d);
    }
  }
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = b.added;
  std::vector<double> r;
  b.problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
  double sum_sq = 0.0;
  for (double v : r) sum_sq += v * v;
  EXPECT_EQ(static_cast<int>(r.size()), pairs_in_reach);
  ASSERT_GT(expected, 0.0) << "the fixture's random poses should interpenetrate somewhere";
  EXPECT_NEAR(sum_sq, expected, 1e-12 * (1.0 + expected));
}

TEST(LossRegistry, RejectsDuplicatesAndListsSorted) {
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  EXPECT_THROW(registry.Register(SmoothnessLossInfo()), Error);
  EXPECT_EQ(registry.Find("nope"), nullptr);
  const auto names = registry.Names();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_EQ(names.size(), 9u);
}

TEST(RefineWindows, CoverEveryFrameWithTheOverlap) {
  EXPECT_EQ(RefineWindows(100, 300, 30), (std::vector<std::pair<int, int>>{{0, 100}}));
  for (int T : {301, 555, 1000, 2999}) {
    const auto w = RefineWindows(T, 300, 30);
    ASSERT_GT(w.size(), 1u);
    EXPECT_EQ(w.front().first, 0);
    EXPECT_EQ(w.back().second, T);
    for (size_t i = 0; i < w.size(); ++i) {
      EXPECT_LE(w[i].second - w[i].first, 300);
      if (i > 0) {
        EXPECT_EQ(w[i - 1].second - w[i].first, 30) << T;
      }
    }
  }
}

}  // namespace
}  // namespace ikeer::retarget
