// Dynamic balance (filters/balance.h): the ZMP of a point-mass swing against its hand-derived
// value, the centroidal angular momentum and its rate against an independent computation (body
// velocities from the analytic Jacobians, the rate by finite differences of that), and the
// support feet taken from the retargeting's contact labels rather than a height test.
#include "filters/balance.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::filters {
namespace {

using retarget::RobotModel;
using retarget::RobotTrajectory;

// A pendulum: a massless root and, 0.8 m below a pivot about y, a 3 kg point mass (no inertia).
constexpr char kPendulumUrdf[] = R"(<?xml version="1.0"?>
<robot name="pendulum">
  <link name="base">
    <inertial><origin xyz="0 0 0"/><mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="bob"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="50" effort="10"/>
  </joint>
  <link name="bob">
    <inertial><origin xyz="0 0 -0.8"/><mass value="3"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
</robot>
)";

RobotTrajectory Sampled(int T, double fps, int nq) {
  RobotTrajectory traj;
  traj.fps = fps;
  traj.p_WR = Eigen::MatrixXd::Zero(T, 3);
  traj.R_WR.assign(static_cast<size_t>(T), Eigen::Quaterniond::Identity());
  traj.q = Eigen::MatrixXd::Zero(T, nq);
  return traj;
}

TEST(ZeroMomentPointTest, PointMassSwingMatchesTheHandDerivedZmp) {
  const RobotModel model = RobotModel::FromUrdfString(kPendulumUrdf, "pendulum.urdf");
  // Pivot 1.2 m above the floor, θ(t) = θ0 sin(ωt) about +y: rotating (0, 0, −l) by θ about y
  // puts the bob at c = (−l sin θ, 0, H − l cos θ).
  const double l = 0.8, H = 1.2, theta0 = 0.4, w = 2.0, fps = 1000.0;
  const int T = 2001;
  RobotTrajectory traj = Sampled(T, fps, 1);
  for (int t = 0; t < T; ++t) {
    traj.p_WR(t, 2) = H;
    traj.q(t, 0) = theta0 * std::sin(w * t / fps);
  }
  const CentroidalMotion cm = ComputeCentroidalMotion(model, traj);
  EXPECT_DOUBLE_EQ(cm.mass, 3.0);
  double worst = 0.0;
  for (int t = 5; t < T - 5; t += 37) {
    const double s = t / fps;
    const double th = theta0 * std::sin(w * s);
    const double thd = theta0 * w * std::cos(w * s);
    const double thdd = -theta0 * w * w * std::sin(w * s);
    // c_x = −l sin θ, c_z = H − l cos θ and their second derivatives, by hand.
    const double cx = -l * std::sin(th), cz = H - l * std::cos(th);
    const double ax = -l * (std::cos(th) * thdd - std::sin(th) * thd * thd);
    const double az = l * (std::sin(th) * thdd + std::cos(th) * thd * thd);
    ASSERT_NEAR(cm.p_WCm(t, 0), cx, 1e-12);
    ASSERT_NEAR(cm.p_WCm(t, 2), cz, 1e-12);
    // A point mass has no angular momentum about its own centre.
    ASSERT_LT(cm.L_Cm.row(t).norm(), 1e-9);
    const double zmp_x = cx - cz * ax / (az + kGravity);
    const Eigen::Vector2d p = ZeroMomentPoint(cm, t);
    worst = std::max(worst, std::abs(p.x() - zmp_x));
    EXPECT_NEAR(p.y(), 0.0, 1e-9);
  }
  // Central differences at 1 kHz: O((ω Δt)²) of the ~0.1 m swing term.
  EXPECT_LT(worst, 1e-5);

  // At constant height (a horizontal swing of the root) the ZMP is x_c − z_c ẍ_c / g exactly
  // for the discrete acceleration the sampling gives.
  RobotTrajectory slide = Sampled(400, 30.0, 1);
  for (int t = 0; t < 400; ++t) {
    slide.p_WR(t, 0) = 0.05 * std::sin(3.0 * t / 30.0);
    slide.p_WR(t, 2) = H;
  }
  const CentroidalMotion cs = ComputeCentroidalMotion(model, slide);
  for (int t = 1; t < 399; t += 13) {
    const double xdd = (slide.p_WR(t + 1, 0) - 2 * slide.p_WR(t, 0) + slide.p_WR(t - 1, 0)) * 900;
    EXPECT_NEAR(ZeroMomentPoint(cs, t).x(), slide.p_WR(t, 0) - (H - l) * xdd / kGravity, 1e-12);
  }
}

TEST(ZeroMomentPointTest, FallingFasterThanGravityHasNoZmp) {
  const RobotModel model = RobotModel::FromUrdfString(kPendulumUrdf, "pendulum.urdf");
  RobotTrajectory drop = Sampled(5, 10.0, 1);
  for (int t = 0; t < 5; ++t) drop.p_WR(t, 2) = 2.0 - 10.0 * t * t / 100.0;  // z̈ = −20 m/s²
  const CentroidalMotion cm = ComputeCentroidalMotion(model, drop);
  EXPECT_FALSE(ZeroMomentPoint(cm, 2).allFinite());
  EXPECT_THROW(ZeroMomentPoint(cm, 5), Error);
}

// The G1 moving every joint and turning its root: L from finite differences of FK poses
// (ComputeCentroidalMotion) against L from the analytic Jacobians at the exact velocities, and
// L̇ against a fine central difference of that independent L.
TEST(CentroidalMotionTest, AngularMomentumMatchesJacobianVelocities) {
  const retarget::RobotDescription g1 = retarget::LoadRobotDescription(
      testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml");
  const RobotModel& model = g1.model;
  const int nq = model.num_q();
  const Eigen::VectorXd lo = model.lower_limits(), hi = model.upper_limits();
  const double fps = 2000.0;
  const auto q_of = [&](double s, Eigen::VectorXd* q, Eigen::VectorXd* qd) {
    q->resize(nq);
    qd->resize(nq);
    for (int j = 0; j < nq; ++j) {
      const double mid = 0.5 * (lo[j] + hi[j]), amp = 0.3 * (hi[j] - lo[j]);
      const double w = 1.0 + 0.37 * j, ph = 0.5 * j;
      (*q)(j) = mid + amp * std::sin(w * s + ph);
      (*qd)(j) = amp * w * std::cos(w * s + ph);
    }
  };
  const auto root_of = [](double s, Eigen::Vector3d* p, Eigen::Vector3d* pd, double* yaw,
                          double* yawd) {
    *p = Eigen::Vector3d(0.1 * std::sin(2 * s), 0.05 * std::cos(3 * s), 0.75 + 0.02 * s);
    *pd = Eigen::Vector3d(0.2 * std::cos(2 * s), -0.15 * std::sin(3 * s), 0.02);
    *yaw = 0.6 * std::sin(1.5 * s);
    *yawd = 0.9 * std::cos(1.5 * s);
  };
  // Independent L(s): v_b = J_b ẋ + ω_R × (p_b − p_WR), ω_b = J_ω ẋ + ω_R (root turning about z).
  const auto independent_L = [&](double s) {
    Eigen::VectorXd q, qd;
    q_of(s, &q, &qd);
    Eigen::Vector3d p_WR, pd;
    double yaw, yawd;
    root_of(s, &p_WR, &pd, &yaw, &yawd);
    const Eigen::Matrix3d R_WR = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix();
    retarget::RobotData<double> data(model);
    retarget::ForwardKinematics(model, p_WR, R_WR, q, &data);
    Eigen::VectorXd xd(3 + nq);
    xd << pd, qd;
    const Eigen::Vector3d w_R = yawd * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d c = retarget::CenterOfMass(model, data);
    Eigen::Vector3d L = Eigen::Vector3d::Zero();
    Eigen::MatrixXd Jp(3, 3 + nq), Jw(3, 3 + nq);
    for (int b = 0; b < model.num_bodies(); ++b) {
      const RobotModel::Body& body = model.body(b);
      const Eigen::Vector3d p = retarget::TransformPoint(data.X_WB[b], body.p_BBcm);
      retarget::BodyPointJacobian(model, data, b, p, Jp);
      retarget::FrameAngularJacobian(model, data, model.FrameIndex(body.link), Jw);
      const Eigen::Vector3d v = Jp * xd + w_R.cross(p - p_WR);
      const Eigen::Vector3d w = Jw * xd + w_R;
      const Eigen::Matrix3d& R = data.X_WB[b].R;
      L += body.mass * (p - c).cross(v) + R * body.I_BBcm_B * R.transpose() * w;
    }
    return L;
  };

  const int T = 801;
  RobotTrajectory traj = Sampled(T, fps, nq);
  for (int t = 0; t < T; ++t) {
    Eigen::VectorXd q, qd;
    q_of(t / fps, &q, &qd);
    Eigen::Vector3d p, pd;
    double yaw, yawd;
    root_of(t / fps, &p, &pd, &yaw, &yawd);
    traj.q.row(t) = q.transpose();
    traj.p_WR.row(t) = p.transpose();
    traj.R_WR[static_cast<size_t>(t)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  }
  const CentroidalMotion cm = ComputeCentroidalMotion(model, traj);
  double L_scale = 0.0, L_err = 0.0, Ld_scale = 0.0, Ld_err = 0.0;
  for (int t = 10; t < T - 10; t += 41) {
    const double s = t / fps;
    const Eigen::Vector3d L = independent_L(s);
    const double h = 1e-4;
    const Eigen::Vector3d Ld = (independent_L(s + h) - independent_L(s - h)) / (2 * h);
    L_scale = std::max(L_scale, L.norm());
    Ld_scale = std::max(Ld_scale, Ld.norm());
    L_err = std::max(L_err, (cm.L_Cm.row(t).transpose() - L).norm());
    Ld_err = std::max(Ld_err, (cm.Ld_Cm.row(t).transpose() - Ld).norm());
  }
  ASSERT_GT(L_scale, 0.5);   // kg m²/s: the motion is not trivial
  ASSERT_GT(Ld_scale, 1.0);  // N m
  EXPECT_LT(L_err, 1e-4 * L_scale);
  EXPECT_LT(Ld_err, 1e-3 * Ld_scale);
}

TEST(MeasureBalanceTest, SupportFeetComeFromTheContactLabels) {
  const retarget::RobotDescription g1 = retarget::LoadRobotDescription(
      testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml");
  const RobotModel& model = g1.model;
  // The zero pose, lifted so that the lowest sole point of either foot hovers 5 mm.
  RobotTrajectory traj = Sampled(10, 30.0, model.num_q());
  retarget::RobotData<double> data(model);
  retarget::ForwardKinematics(model, Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity(),
                              Eigen::VectorXd::Zero(model.num_q()).eval(), &data);
  double lowest = 1e9;
  for (const retarget::FootDescription& f : g1.feet) {
    for (int pt : f.contact_points) lowest = std::min(lowest, data.p_WP[pt].z());
  }
  for (int t = 0; t < 10; ++t) traj.p_WR(t, 2) = 0.005 - lowest;

  // No labels: the 2.5 mm height test finds no support at all.
  const BalanceTrace by_height = MeasureBalance(g1, traj, 0.0025);
  EXPECT_EQ(by_height.support_frames, 0);
  EXPECT_TRUE(std::isnan(by_height.zmp_outside_max()));

  // Both feet labelled in contact: both soles support; the standing robot's ZMP (= its CoM
  // projection, nothing moves) is inside the two-foot polygon.
  traj.contacts = Eigen::MatrixXd::Ones(10, 2);
  const BalanceTrace both = MeasureBalance(g1, traj, 0.0025);
  EXPECT_EQ(both.support_frames, 10);
  EXPECT_LT(both.zmp_outside_max(), -0.01);
  EXPECT_NEAR(both.zmp_outside_max(), both.com_outside_max(), 1e-9);

  // Only the left foot: the CoM between the feet is outside that one foot's polygon.
  traj.contacts.col(1).setZero();
  const BalanceTrace left = MeasureBalance(g1, traj, 0.0025);
  EXPECT_EQ(left.support_frames, 10);
  EXPECT_GT(left.zmp_outside_max(), 0.03);
  EXPECT_EQ(left.unloaded_frames, 0);
}

// A robot labelled in contact while it falls faster than g (root dropping by z = −8 t² m, an
// acceleration of 16 m/s², hand-derived) has no ZMP: those frames are +inf (off balance for
// the filter), counted as unloaded, and left out of the maximum, which the frames that do have
// a ZMP still give.
TEST(MeasureBalanceTest, FramesWithoutAZmpAreCountedNotMaximised) {
  const retarget::RobotDescription g1 = retarget::LoadRobotDescription(
      testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml");
  const int T = 30;
  const double fps = 30.0;
  RobotTrajectory traj = Sampled(T, fps, g1.model.num_q());
  traj.contacts = Eigen::MatrixXd::Ones(T, 2);
  for (int t = 0; t < T; ++t) {
    const double s = t / fps;
    traj.p_WR(t, 2) = 0.8 - (t >= 15 ? 8.0 * (s - 0.5) * (s - 0.5) : 0.0);
  }
  const BalanceTrace b = MeasureBalance(g1, traj, 0.0025);
  EXPECT_EQ(b.support_frames, T);
  EXPECT_GE(b.unloaded_frames, 10);  // the falling frames away from the start of the fall
  EXPECT_LE(b.unloaded_frames, 16);
  int inf = 0;
  for (double z : b.zmp_outside) inf += std::isinf(z) ? 1 : 0;
  EXPECT_EQ(inf, b.unloaded_frames);
  EXPECT_TRUE(std::isfinite(b.zmp_outside_max()));
  EXPECT_LT(b.zmp_outside_max(), 0.0);  // standing still before the fall: inside both feet
}

// A foot on the floor bears weight whatever the labels say: the H1 (soles 3 cm wide, feet
// 0.4 m apart) standing still on both feet while the labels (the human's) have lifted the right
// foot. Judged on the labelled left foot alone, its CoM between the feet is ~0.2 m outside the
// polygon (a balance drop for a robot that is standing); with the right foot's sole on the floor
// counted, it is inside the two-foot polygon. 5 mm above the floor only the label counts.
TEST(MeasureBalanceTest, AFootOnTheFloorSupportsWhateverTheLabels) {
  const retarget::RobotDescription h1 =
      retarget::LoadRobotDescription(testing::SourceDir() / "configs/robots/unitree_h1/robot.yaml");
  const RobotModel& model = h1.model;
  RobotTrajectory traj = Sampled(10, 30.0, model.num_q());
  retarget::RobotData<double> data(model);
  retarget::ForwardKinematics(model, Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity(),
                              Eigen::VectorXd::Zero(model.num_q()).eval(), &data);
  double lowest = 1e9;
  for (const retarget::FootDescription& f : h1.feet) {
    for (int pt : f.contact_points) lowest = std::min(lowest, data.p_WP[pt].z());
  }
  const Eigen::Vector3d p_WCm = retarget::CenterOfMass(model, data);
  double foot_y = 0;  // the left sole's centre line
  for (int pt : h1.foot("left").contact_points) foot_y += data.p_WP[pt].y() / 4;
  ASSERT_GT(foot_y - p_WCm.y(), 0.15);  // the CoM is far from either foot (wide stance)
  traj.contacts = Eigen::MatrixXd::Zero(10, 2);
  traj.contacts.col(0).setOnes();  // the labels: left foot only

  for (int t = 0; t < 10; ++t) traj.p_WR(t, 2) = -lowest;  // both soles on the floor
  const BalanceTrace standing = MeasureBalance(h1, traj, 0.0025);
  EXPECT_EQ(standing.support_frames, 10);
  EXPECT_LT(standing.com_outside_max(), -0.05);  // inside the two-foot polygon
  EXPECT_NEAR(standing.zmp_outside_max(), standing.com_outside_max(), 1e-9);

  for (int t = 0; t < 10; ++t) traj.p_WR(t, 2) = 0.005 - lowest;  // both 5 mm up
  const BalanceTrace hovering = MeasureBalance(h1, traj, 0.0025);
  EXPECT_EQ(hovering.support_frames, 10);
  // The left sole's polygon is a 3 cm strip: the CoM is (foot_y - 1.5 cm - CoM y) outside.
  EXPECT_NEAR(hovering.com_outside_max(), foot_y - 0.015 - p_WCm.y(), 0.02);
  EXPECT_GT(hovering.com_outside_max(), 0.15);
}

}  // namespace
}  // namespace ikeer::filters
