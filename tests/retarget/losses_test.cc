// The refinement losses: every built-in loss's analytic Jacobian against central differences,
// the NCC residual identity Σ r² = 2T (1 − NCC) (numpy as the independent NCC oracle),
// registry behaviour, and the windowing of the refinement solver.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <sstream>

#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/keypoint_tasks.h"
#include "retarget/metrics/energy_ncc.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/energy_envelope.h"
#include "retarget/stages/refine_solver.h"

namespace ikeer::retarget {
namespace {

using testing::SourceDir;

struct Fixture {
  RobotDescription robot;
  KeypointMap map;
  FrameLayout layout;
  std::unique_ptr<IkSolver> solver;
  RetargetTargets targets;
  Eigen::MatrixXd contacts;
  Eigen::VectorXd energy;
  std::vector<double> x;
  std::vector<Eigen::Matrix3d> R;
  int T = 8;

  Fixture()
      : robot(LoadRobotDescription(SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml")),
        map(KeypointMap::Load(SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", robot)),
        layout(FrameLayout::FromModel(robot.model)) {
    solver = std::make_unique<IkSolver>(robot.model, IkTasksFromMap(map, "refine"), IkOptions{});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int K = map.num_keypoints();
    targets = RetargetTargets(30.0, T, K);
    const int nq = robot.model.num_q();
    const Eigen::VectorXd lo = robot.model.lower_limits(), hi = robot.model.upper_limits();
    x.resize(static_cast<size_t>(T * (3 + nq)));
    for (int t = 0; t < T; ++t) {
      for (int k = 0; k < K; ++k) {
        targets.mutable_position(t, k) = Eigen::Vector3d(u(rng), u(rng), 0.5 + u(rng));
        targets.mutable_rotation(t, k) =
            Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized())
                .toRotationMatrix();
      }
      R.push_back(Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix());
      double* xt = &x[static_cast<size_t>(t * (3 + nq))];
      for (int a = 0; a < 3; ++a) xt[a] = 0.1 * u(rng) + (a == 2 ? 0.05 : 0.0);
      for (int j = 0; j < nq; ++j) {
        // Mostly inside, some joints beyond the soft margin so the hinges are active.
        xt[3 + j] = lo[j] + (hi[j] - lo[j]) * (j % 5 == 0 ? 0.995 : 0.5 + 0.4 * u(rng));
      }
    }
    contacts = Eigen::MatrixXd::Ones(T, 2);
    contacts(3, 1) = 0.0;
    energy.resize(T);
    for (int t = 0; t < T; ++t) energy(t) = u(rng);
  }

  LossContext Context(ceres::Problem* problem, std::vector<ceres::ResidualBlockId>* added) {
    LossContext c;
    c.robot = &robot;
    c.model = &robot.model;
    c.map = &map;
    c.keypoint_solver = solver.get();
    c.targets = &targets;
    c.contacts = &contacts;
    c.audio_energy = &energy;
    c.fps = 30.0;
    c.begin = 0;
    c.end = T;
    c.block_size = 3 + robot.model.num_q();
    c.layout = &layout;
    for (int t = 0; t < T; ++t) {
      c.x.push_back(&x[static_cast<size_t>(t * c.block_size)]);
      c.R_WR.push_back(R[static_cast<size_t>(t)]);
    }
    c.problem = problem;
    c.added = added;
    return c;
  }
};

// Max |analytic − numeric| over every residual block's Jacobian, relative to its scale.
double WorstJacobianError(ceres::Problem* problem,
                          const std::vector<ceres::ResidualBlockId>& blocks, int* checked) {
  double worst = 0.0;
  for (ceres::ResidualBlockId id : blocks) {
    const ceres::CostFunction* cost = problem->GetCostFunctionForResidualBlock(id);
    std::vector<double*> params;
    problem->GetParameterBlocksForResidualBlock(id, &params);
    const int nr = cost->num_residuals();
    const auto& sizes = cost->parameter_block_sizes();
    std::vector<std::vector<double>> J(sizes.size());
    std::vector<double*> Jp;
    for (size_t b = 0; b < sizes.size(); ++b) {
      J[b].assign(static_cast<size_t>(nr * sizes[b]), 0.0);
      Jp.push_back(J[b].data());
    }
    std::vector<double> r(static_cast<size_t>(nr)), rp(r), rm(r);
    if (!cost->Evaluate(params.data(), r.data(), Jp.data())) return 1e9;
    for (size_t b = 0; b < sizes.size(); ++b) {
      for (int c = 0; c < sizes[b]; ++c) {
        const double h = 1e-6;
        const double keep = params[b][c];
        params[b][c] = keep + h;
        cost->Evaluate(params.data(), rp.data(), nullptr);
        params[b][c] = keep - h;
        cost->Evaluate(params.data(), rm.data(), nullptr);
        params[b][c] = keep;
        for (int i = 0; i < nr; ++i) {
          const double numeric =
              (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2 * h);
          const double analytic = J[b][static_cast<size_t>(i * sizes[b] + c)];
          worst = std::max(worst, std::abs(numeric - analytic) / (1.0 + std::abs(numeric)));
        }
      }
    }
    ++*checked;
  }
  return worst;
}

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
                                           "smoothness"));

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

TEST(LossRegistry, RejectsDuplicatesAndListsSorted) {
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  EXPECT_THROW(registry.Register(SmoothnessLossInfo()), Error);
  EXPECT_EQ(registry.Find("nope"), nullptr);
  const auto names = registry.Names();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_EQ(names.size(), 7u);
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
