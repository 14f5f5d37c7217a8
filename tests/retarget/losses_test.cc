// The refinement losses: every built-in loss's analytic Jacobian against central differences,
// the NCC residual identity Σ r² = 2T (1 − NCC) (numpy as the independent NCC oracle),
// registry behaviour, and the windowing of the refinement solver.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <sstream>

#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "filters/balance.h"
#include "retarget/collision_model.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/keypoint_tasks.h"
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
#include "retarget/support_polygon.h"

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

// A human hand resting on the thigh: the tracked pose (every keypoint target where the robot
// is) has the left hand 2-4 cm inside the capsules of the hip (the G1's arms end at hip height:
// a hand on the human thigh maps there), so tracking alone keeps it there; with self_collision
// the refinement puts the hand just beside the hip, near its target.
TEST(SelfCollision, HandOnTheThighEndsBesideIt) {
  Fixture f;
  const RobotModel& model = f.robot.model;
  const int nq = model.num_q(), n = 3 + nq;
  const retarget::CollisionModel collision =
      retarget::CollisionModel::Load(f.robot.collision_path, model);
  int hand = -1;
  for (int c = 0; c < collision.num_capsules(); ++c) {
    if (collision.capsule(c).link == "left_rubber_hand") hand = c;
  }
  ASSERT_GE(hand, 0);
  // The pairs of the hand with the pelvis and the left leg's hip and thigh.
  std::vector<size_t> hip_pairs;
  for (size_t i = 0; i < collision.pairs().size(); ++i) {
    const auto [a, b] = collision.pairs()[i];
    const int other = a == hand ? b : b == hand ? a : -1;
    if (other < 0) continue;
    const std::string& link = collision.capsule(other).link;
    if (link == "pelvis" || link == "left_hip_roll_link" || link == "left_hip_yaw_link") {
      hip_pairs.push_back(i);
    }
  }
  ASSERT_EQ(hip_pairs.size(), 3u);
  RobotData<double> data(model);
  const auto fk = [&](const std::vector<double>& x) {
    ForwardKinematics(model, Eigen::Map<const Eigen::Vector3d>(x.data()),
                      Eigen::Matrix3d::Identity().eval(),
                      Eigen::Map<const Eigen::VectorXd>(x.data() + 3, nq), &data);
  };
  // The hand's smallest signed distance to the hip capsules at the last FK.
  const auto hand_thigh_distance = [&] {
    const std::vector<double> d = collision.PairDistances(data);
    double out = 1e9;
    for (size_t i : hip_pairs) out = std::min(out, d[i]);
    return out;
  };
  // The resting pose: the left arm's joints sampled (seeded) until the hand is 2-4 cm inside
  // the thigh and no other pair interpenetrates by more than that.
  std::vector<double> x0(static_cast<size_t>(n), 0.0);
  x0[2] = 0.8;
  std::vector<int> arm;
  for (const char* j : {"left_shoulder_pitch_joint", "left_shoulder_roll_joint",
                        "left_shoulder_yaw_joint", "left_elbow_joint"}) {
    arm.push_back(model.JointIndex(j));
  }
  std::mt19937_64 rng(13);
  bool found = false;
  for (int trial = 0; trial < 200000 && !found; ++trial) {
    for (int j : arm) {
      std::uniform_real_distribution<double> u(model.joint(j).lower, model.joint(j).upper);
      x0[static_cast<size_t>(3 + j)] = u(rng);
    }
    fk(x0);
    const double depth = -hand_thigh_distance();
    found = depth > 0.02 && depth < 0.04 && collision.Deepest(data).depth_m <= depth + 1e-12;
  }
  ASSERT_TRUE(found) << "no resting pose found";

  f.T = 1;
  f.R = {Eigen::Matrix3d::Identity()};
  f.contacts = Eigen::MatrixXd::Zero(1, 2);
  f.energy = Eigen::VectorXd::Zero(1);
  const int K = f.map.num_keypoints();
  f.targets = RetargetTargets(30.0, 1, K);
  fk(x0);
  for (int k = 0; k < K; ++k) {
    const Keypoint& kp = f.map.keypoint(k);
    f.targets.mutable_position(0, k) = data.X_WB[kp.body] * kp.p_BP;
    f.targets.mutable_rotation(0, k) = FramePose(model, data, kp.rotation_frame).R;
  }
  const int wrist = f.map.KeypointIndex("left_wrist");

  // Outer iterations as the refinement runs them: the problem rebuilt at each iterate.
  const auto solve = [&](bool with_collision) {
    f.x = x0;
    LossRegistry registry;
    RegisterBuiltinLosses(&registry);
    std::vector<std::pair<std::unique_ptr<Loss>, double>> losses;
    for (const auto& [name, weight] : std::vector<std::pair<std::string, double>>{
             {"keypoints", 1.0}, {"self_collision", 1000.0}}) {
      if (name == "self_collision" && !with_collision) continue;
      const LossInfo* info = registry.Find(name);
      losses.emplace_back(info->create(curation::DefaultParams(info->params)), weight);
      losses.back().first->Bind(f.robot, f.map);
    }
    for (int outer = 0; outer < 4; ++outer) {
      ceres::Problem problem;
      std::vector<ceres::ResidualBlockId> added;
      LossContext ctx = f.Context(&problem, &added);
      ctx.layout = nullptr;  // whole-frame blocks: one bound per joint below
      ctx.outer_iteration = outer;
      for (auto& [loss, weight] : losses) loss->AddResiduals(ctx, weight);
      for (int j = 0; j < nq; ++j) {
        problem.SetParameterLowerBound(f.x.data(), 3 + j, model.joint(j).lower);
        problem.SetParameterUpperBound(f.x.data(), 3 + j, model.joint(j).upper);
      }
      ceres::Solver::Options o;
      o.max_num_iterations = 30;
      o.linear_solver_type = ceres::DENSE_QR;
      ceres::Solver::Summary summary;
      ceres::Solve(o, &problem, &summary);
    }
    fk(f.x);
  };

  solve(false);
  EXPECT_GT(-hand_thigh_distance(), 0.02) << "tracking alone keeps the hand in the thigh";

  solve(true);
  const double gap = hand_thigh_distance();
  std::printf("hand-hip gap with self_collision: %.4f m\n", gap);
  EXPECT_GE(gap, -0.001) << "the hand still penetrates the thigh";
  EXPECT_LE(gap, 0.02) << "the hand should rest just beside the thigh";
  EXPECT_LE(collision.Deepest(data).depth_m, 0.001);
  const Keypoint& kp = f.map.keypoint(wrist);
  EXPECT_LT(((data.X_WB[kp.body] * kp.p_BP) - f.targets.position(0, wrist)).norm(), 0.08);
}

// The robot stands on both feet (zero pose, soles on the floor) and its whole body sways along
// x, x(t) = A sin(ω t): every body translates with the root, so the CoM's acceleration is the
// root's and the point-mass ZMP is, by hand, p_x = c_x − c_z a_x / g with a_x the root's second
// difference, p_y = c_y. The support polygon translates with the feet: its front edge is the
// line x = (the toes' x), its back edge x = (the heels' x).
struct SwayingStance {
  Fixture f;
  double c_z = 0.0, c_y = 0.0;             // CoM height and y (constant)
  std::vector<double> c_x, toe_x, heel_x;  // per frame
  static constexpr double kAmplitude = 0.03, kHz = 2.5;

  SwayingStance() {
    const RobotModel& model = f.robot.model;
    const int nq = model.num_q(), n = 3 + nq;
    RobotData<double> data(model);
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(nq);
    ForwardKinematics(model, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), q0, &data);
    double z_min = 1e9;
    for (const FootDescription& foot : f.robot.feet) {
      for (int pt : foot.contact_points) z_min = std::min(z_min, data.p_WP[pt].z());
    }
    f.R.assign(static_cast<size_t>(f.T), Eigen::Matrix3d::Identity());
    f.contacts = Eigen::MatrixXd::Ones(f.T, 2);
    for (int t = 0; t < f.T; ++t) {
      const double x = kAmplitude * std::sin(2 * M_PI * kHz * t / 30.0);
      double* xt = &f.x[static_cast<size_t>(t * n)];
      xt[0] = x;
      xt[1] = 0.0;
      xt[2] = -z_min;
      for (int j = 0; j < nq; ++j) xt[3 + j] = 0.0;
      ForwardKinematics(model, Eigen::Vector3d(x, 0, -z_min), Eigen::Matrix3d::Identity(), q0,
                        &data);
      const Eigen::Vector3d c = CenterOfMass(model, data);
      c_x.push_back(c.x());
      c_y = c.y();
      c_z = c.z();
      double toe = -1e9, heel = 1e9;
      for (const FootDescription& foot : f.robot.feet) {
        for (int pt : foot.contact_points) {
          toe = std::max(toe, data.p_WP[pt].x());
          heel = std::min(heel, data.p_WP[pt].x());
        }
      }
      toe_x.push_back(toe);
      heel_x.push_back(heel);
    }
  }
  // The hand-derived ZMP x of frame t (0 < t < T − 1).
  double ZmpX(int t) const {
    const size_t u = static_cast<size_t>(t);
    const double a_x = 900.0 * (c_x[u + 1] - 2 * c_x[u] + c_x[u - 1]);
    return c_x[u] - c_z * a_x / kStandardGravity;
  }
};

TEST(ZmpLoss, ASwayingStanceHasTheHandDerivedResidual) {
  SwayingStance s;
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  const LossInfo* info = registry.Find("zmp");
  ASSERT_NE(info, nullptr);
  std::unique_ptr<Loss> loss = info->create(curation::DefaultParams(info->params));
  loss->Bind(s.f.robot, s.f.map);
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> added;
  LossContext ctx = s.f.Context(&problem, &added);
  const double weight = 2.5, margin = 0.01;
  loss->AddResiduals(ctx, weight);
  ASSERT_EQ(added.size(), static_cast<size_t>(s.f.T - 2)) << "one block per interior frame";
  int active = 0;
  for (size_t k = 0; k < added.size(); ++k) {
    const int t = static_cast<int>(k) + 1;
    const double p_x = s.ZmpX(t);
    // The most violated edge is the front or the back one (the ZMP stays at y = c_y, well
    // inside the side edges).
    const double worst =
        std::max(p_x - s.toe_x[static_cast<size_t>(t)], s.heel_x[static_cast<size_t>(t)] - p_x);
    const double expected = std::sqrt(weight) * std::max(0.0, worst + margin);
    double r = 0.0;
    problem.EvaluateResidualBlock(added[k], false, nullptr, &r, nullptr);
    EXPECT_NEAR(r, expected, 1e-9) << "frame " << t << ", ZMP x " << p_x;
    if (expected > 0.0) ++active;
  }
  // A 3 cm sway at 2.5 Hz puts the ZMP ~0.5 m off the CoM: most frames are outside the feet.
  EXPECT_GE(active, 4);
  int checked = 0;
  EXPECT_LT(WorstJacobianError(&problem, added, &checked), 1e-4);
}

// The refinement with the zmp loss: the keypoints pull the robot into the sway, the zmp loss
// pulls its ZMP back over the feet (with the smoothness loss, as every job runs it: alone, the
// window's ends let the optimiser bounce the CoM vertically instead). Judged by the balance
// check's own ZMP (filters/balance.h, with the angular-momentum rate the loss leaves out), an
// independent computation.
TEST(ZmpLoss, RefinementPullsTheZmpBackOverTheFeet) {
  SwayingStance s;
  Fixture& f = s.f;
  const RobotModel& model = f.robot.model;
  const int nq = model.num_q(), n = 3 + nq, K = f.map.num_keypoints();
  RobotData<double> data(model);
  for (int t = 0; t < f.T; ++t) {
    const double* xt = &f.x[static_cast<size_t>(t * n)];
    ForwardKinematics(model, Eigen::Map<const Eigen::Vector3d>(xt), Eigen::Matrix3d::Identity(),
                      Eigen::Map<const Eigen::VectorXd>(xt + 3, nq), &data);
    for (int k = 0; k < K; ++k) {
      const Keypoint& kp = f.map.keypoint(k);
      f.targets.mutable_position(t, k) = data.X_WB[kp.body] * kp.p_BP;
      f.targets.mutable_rotation(t, k) = FramePose(model, data, kp.rotation_frame).R;
    }
  }
  const std::vector<double> x_sway = f.x;
  // Max over the interior frames of how far the full ZMP lies outside the two soles' hull.
  const auto zmp_outside = [&] {
    RobotTrajectory traj;
    traj.fps = 30.0;
    traj.p_WR.resize(f.T, 3);
    traj.q.resize(f.T, nq);
    for (int t = 0; t < f.T; ++t) {
      const double* xt = &f.x[static_cast<size_t>(t * n)];
      traj.p_WR.row(t) = Eigen::Map<const Eigen::RowVector3d>(xt);
      traj.q.row(t) = Eigen::Map<const Eigen::RowVectorXd>(xt + 3, nq);
      traj.R_WR.push_back(Eigen::Quaterniond::Identity());
    }
    const filters::CentroidalMotion cm = filters::ComputeCentroidalMotion(model, traj);
    double worst = -1e9;
    for (int t = 1; t + 1 < f.T; ++t) {
      const Eigen::Vector3d p_WR = traj.p_WR.row(t).transpose();
      const Eigen::VectorXd q = traj.q.row(t).transpose();
      ForwardKinematics(model, p_WR, Eigen::Matrix3d::Identity(), q, &data);
      std::vector<Eigen::Vector2d> soles;
      for (const FootDescription& foot : f.robot.feet) {
        for (int pt : foot.contact_points) soles.push_back(data.p_WP[pt].head<2>());
      }
      worst = std::max(
          worst, SignedDistanceToConvexPolygon(ConvexHull(soles), filters::ZeroMomentPoint(cm, t)));
    }
    return worst;
  };
  const double before = zmp_outside();
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  std::vector<std::pair<std::unique_ptr<Loss>, double>> losses;
  for (const auto& [name, weight] : std::vector<std::pair<std::string, double>>{
           {"keypoints", 1.0}, {"smoothness", 1e-4}, {"zmp", 1000.0}}) {
    const LossInfo* info = registry.Find(name);
    losses.emplace_back(info->create(curation::DefaultParams(info->params)), weight);
    losses.back().first->Bind(f.robot, f.map);
  }
  for (int outer = 0; outer < 4; ++outer) {
    ceres::Problem problem;
    std::vector<ceres::ResidualBlockId> added;
    LossContext ctx = f.Context(&problem, &added);
    ctx.outer_iteration = outer;
    for (auto& [loss, weight] : losses) loss->AddResiduals(ctx, weight);
    ceres::Solver::Options o;
    o.max_num_iterations = 30;
    o.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    ceres::Solve(o, &problem, &summary);
  }
  const double after = zmp_outside();
  std::printf("ZMP outside the feet: %.3f m swaying, %.3f m refined with zmp\n", before, after);
  EXPECT_GT(before, 0.2);
  EXPECT_LT(after, 0.01) << "the ZMP should be back over the feet";
  // Not by standing still somewhere else: the robot still follows the sway's mean place.
  double mean_shift = 0.0;
  for (int t = 0; t < f.T; ++t) {
    mean_shift += f.x[static_cast<size_t>(t * n)] - x_sway[static_cast<size_t>(t * n)];
  }
  EXPECT_LT(std::abs(mean_shift / f.T), 0.02);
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
