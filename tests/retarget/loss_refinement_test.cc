// Refinement solves with the built-in losses, judged by computations outside them: the hand
// resting on the thigh ends beside it with self_collision (the collision model's own distances),
// and a swaying stance's ZMP, by hand for the zmp loss's residual and by the balance check's
// full ZMP (filters/balance.h) after the refinement pulls it back over the feet.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "common/loss_fixture.h"
#include "filters/balance.h"
#include "retarget/collision_model.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_trajectory.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/support_polygon.h"

namespace ikeer::retarget {
namespace {

using loss_testing::BoundBuiltinLosses;
using loss_testing::Fixture;
using loss_testing::SolveOuterIterations;
using loss_testing::WeightedLosses;
using loss_testing::WorstJacobianError;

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

  const auto solve = [&](bool with_collision) {
    f.x = x0;
    WeightedLosses losses =
        with_collision ? BoundBuiltinLosses(f, {{"keypoints", 1.0}, {"self_collision", 1000.0}})
                       : BoundBuiltinLosses(f, {{"keypoints", 1.0}});
    SolveOuterIterations(&f, &losses, /*joint_bounds=*/true);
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
  WeightedLosses losses =
      BoundBuiltinLosses(f, {{"keypoints", 1.0}, {"smoothness", 1e-4}, {"zmp", 1000.0}});
  SolveOuterIterations(&f, &losses, /*joint_bounds=*/false);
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

}  // namespace
}  // namespace ikeer::retarget
