// TrajectoryFk, the FK cache of a finished trajectory: every frame equals an independent
// per-frame ForwardKinematics (bit for bit, root quaternion normalised first), the CoM equals
// CenterOfMass of that frame, Matches() notices any change of q, p_WR, R_WR or the model, and a
// slice is the FK of the sliced trajectory.
#include "retarget/trajectory_fk.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "common/g1_fixture.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {
namespace {

using testing::G1;

// A random G1 trajectory (seeded): joints in their limits, unnormalised root quaternions.
RobotTrajectory RandomTrajectory(int T, uint32_t seed) {
  const RobotModel& model = G1().model;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotTrajectory traj;
  traj.fps = 30;
  traj.p_WR.resize(T, 3);
  traj.q.resize(T, model.num_q());
  for (int t = 0; t < T; ++t) {
    traj.p_WR.row(t) = Eigen::RowVector3d(u(rng), u(rng), 0.7 + 0.1 * u(rng));
    traj.R_WR.emplace_back(1.0 + u(rng), 0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
    for (int j = 0; j < model.num_q(); ++j) {
      const double lo = model.joint(j).lower, hi = model.joint(j).upper;
      traj.q(t, j) = lo + (hi - lo) * u(rng);
    }
  }
  return traj;
}

TEST(TrajectoryFk, EveryFrameIsThePerFrameFk) {
  const RobotModel& model = G1().model;
  const RobotTrajectory traj = RandomTrajectory(12, 3);
  const TrajectoryFk fk(model, traj);
  ASSERT_EQ(fk.frames(), 12);
  RobotData<double> data(model);
  for (int t = 0; t < traj.frames(); ++t) {
    const Eigen::Matrix3d R_WR = traj.R_WR[t].normalized().toRotationMatrix();
    ForwardKinematics(model, Eigen::Vector3d(traj.p_WR.row(t).transpose()), R_WR,
                      Eigen::VectorXd(traj.q.row(t).transpose()), &data);
    for (int b = 0; b < model.num_bodies(); ++b) {
      EXPECT_EQ(fk.frame(t).X_WB[b].R, data.X_WB[b].R) << t << " " << b;
      EXPECT_EQ(fk.frame(t).X_WB[b].p, data.X_WB[b].p) << t << " " << b;
    }
    for (int p = 0; p < model.num_points(); ++p) EXPECT_EQ(fk.frame(t).p_WP[p], data.p_WP[p]);
    EXPECT_EQ(fk.p_WCm(t), CenterOfMass(model, data));
    const Eigen::Vector3d p_BP(0.01, -0.02, 0.03);
    EXPECT_EQ(fk.Point(t, 5, p_BP), TransformPoint(data.X_WB[5], p_BP));
  }
}

TEST(TrajectoryFk, MatchesOnlyTheTrajectoryAndModelItWasMadeFrom) {
  const RobotModel& model = G1().model;
  const RobotTrajectory traj = RandomTrajectory(6, 5);
  const TrajectoryFk fk(model, traj);
  EXPECT_TRUE(fk.Matches(model, traj));
  RobotTrajectory relabelled = traj;  // contacts and fps are not FK inputs
  relabelled.contacts = Eigen::MatrixXd::Ones(6, 2);
  relabelled.fps = 50;
  EXPECT_TRUE(fk.Matches(model, relabelled));
  RobotTrajectory changed = traj;
  changed.q(4, 7) += 1e-12;
  EXPECT_FALSE(fk.Matches(model, changed));
  changed = traj;
  changed.p_WR(0, 2) -= 1e-9;
  EXPECT_FALSE(fk.Matches(model, changed));
  changed = traj;
  changed.R_WR[3].x() += 1e-9;
  EXPECT_FALSE(fk.Matches(model, changed));
  EXPECT_FALSE(fk.Matches(model, traj.Slice(0, 5)));
  const RobotModel copy = model;  // equal numbers, another object: not the cache's model
  EXPECT_FALSE(fk.Matches(copy, traj));
}

TEST(TrajectoryFk, ASliceIsTheFkOfTheSlicedTrajectory) {
  const RobotModel& model = G1().model;
  const RobotTrajectory traj = RandomTrajectory(10, 9);
  const TrajectoryFk piece = TrajectoryFk(model, traj).Slice(3, 8);
  const TrajectoryFk direct(model, traj.Slice(3, 8));
  ASSERT_EQ(piece.frames(), 5);
  EXPECT_TRUE(piece.Matches(model, traj.Slice(3, 8)));
  for (int t = 0; t < 5; ++t) {
    for (int b = 0; b < model.num_bodies(); ++b) {
      EXPECT_EQ(piece.frame(t).X_WB[b].p, direct.frame(t).X_WB[b].p);
    }
    EXPECT_EQ(piece.p_WCm(t), direct.p_WCm(t));
  }
  EXPECT_THROW(TrajectoryFk(model, traj).Slice(4, 11), Error);
}

TEST(TrajectoryFk, RefusesATrajectoryThatDoesNotFitTheModel) {
  const RobotModel& model = G1().model;
  RobotTrajectory traj = RandomTrajectory(4, 1);
  traj.R_WR.pop_back();
  EXPECT_THROW(TrajectoryFk(model, traj), Error);
  traj = RandomTrajectory(4, 1);
  traj.q.conservativeResize(4, model.num_q() - 1);
  EXPECT_THROW(TrajectoryFk(model, traj), Error);
}

}  // namespace
}  // namespace ikeer::retarget
