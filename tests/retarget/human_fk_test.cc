// Human FK of SMPL-X poses into the robot frame, and the rotation / frame-conversion helpers it
// rests on. Oracles: Eigen::AngleAxis and Eigen::Quaternion for Rodrigues, KDL frames for the
// kinematic chain, and hand-derived positions (rest skeleton figures from smplx_skeleton.csv,
// rotations by ±90° worked out on paper).
#include <ceres/jet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <kdl/frames.hpp>
#include <random>
#include <vector>

#include "common/rest_motion.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/frame_conversion.h"
#include "retarget/human_fk.h"
#include "retarget/rotation.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::RestSmplxMotion;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

Eigen::Matrix3d RotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d RotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d RotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

void SetJointPose(io::SmplxMotion* m, int t, int j, const Eigen::Vector3d& aa) {
  m->poses.block<1, 3>(t, 3 * j) = aa.transpose();
}

// ---------------------------------------------------------------- rotation.h

TEST(RotationTest, RodriguesMatchesEigenAngleAxisOnRandomVectors) {
  std::mt19937_64 rng(20240501);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  std::uniform_real_distribution<double> log_tiny(-16.0, -3.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d axis = RandomUnit(rng);
    // Half ordinary angles, half tiny ones down to 1e-16 (the Taylor branch and its edge).
    const double a = (i % 2 == 0) ? angle(rng) : std::pow(10.0, log_tiny(rng));
    const Eigen::Vector3d w = a * axis;
    const Eigen::Matrix3d R = AxisAngleToRotation(w);
    const Eigen::Matrix3d R_eigen = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    EXPECT_LT((R - R_eigen).cwiseAbs().maxCoeff(), 1e-15) << "angle " << a;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 4e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
    // The rotation's effect at first order, I + [w]x, must show even for the tiniest angles.
    if (a < 1e-6) {
      EXPECT_LT((R - (Eigen::Matrix3d::Identity() + Skew(w))).cwiseAbs().maxCoeff(), 1e-17 + a * a);
      EXPECT_NE(R(1, 0), 0.0) << "a tiny rotation must not round to the identity";
    }
  }
  EXPECT_EQ(AxisAngleToRotation(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  // Either side of the series threshold.
  for (double a :
       {std::sqrt(kSmallAngleSquared) * 0.999999, std::sqrt(kSmallAngleSquared) * 1.000001}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
    EXPECT_LT((AxisAngleToRotation(a * axis) - Eigen::AngleAxisd(a, axis).toRotationMatrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-16);
  }
}

TEST(RotationTest, QuaternionMatchesEigen) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d axis = RandomUnit(rng);
    const double a = (i % 3 == 0) ? 1e-9 * angle(rng) : angle(rng);
    const Eigen::Quaterniond q = AxisAngleToQuaternion(Eigen::Vector3d(a * axis));
    const Eigen::Quaterniond q_eigen(Eigen::AngleAxisd(a, axis));
    EXPECT_LT((q.coeffs() - q_eigen.coeffs()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((q.toRotationMatrix() - AxisAngleToRotation(Eigen::Vector3d(a * axis)))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
  }
}

TEST(RotationTest, JetDerivativeAtZeroIsTheCrossProductMatrix) {
  // d/dw (R(w) v) at w = 0 is −[v]x (since R(w) v ≈ v + w × v); autodiff must see it, finite.
  using Jet = ceres::Jet<double, 3>;
  Eigen::Matrix<Jet, 3, 1> w;
  for (int k = 0; k < 3; ++k) w(k) = Jet(0.0, k);
  const Eigen::Matrix<Jet, 3, 3> R = AxisAngleToRotation(w);
  const Eigen::Vector3d v(0.3, -1.2, 0.7);
  const Eigen::Matrix<Jet, 3, 1> Rv = R * v.cast<Jet>();
  const Eigen::Matrix3d expected = -Skew(v);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(Rv(i).a, v(i));
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(Rv(i).v[k]));
      EXPECT_NEAR(Rv(i).v[k], expected(i, k), 1e-15);
    }
  }
}

TEST(RotationTest, SixDIsTheFirstTwoColumnsAndRoundTrips) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle(rng), RandomUnit(rng)).toRotationMatrix();
    const Eigen::Matrix<double, 6, 1> r6 = RotationTo6D(R);
    EXPECT_EQ(r6.head<3>(), R.col(0));
    EXPECT_EQ(r6.tail<3>(), R.col(1));
    EXPECT_LT((RotationFrom6D(r6) - R).cwiseAbs().maxCoeff(), 1e-14);
    // A perturbed 6-vector still decodes to a proper rotation whose first column is the
    // normalised first half.
    Eigen::Matrix<double, 6, 1> noisy = r6;
    for (int k = 0; k < 6; ++k) noisy(k) += noise(rng);
    const Eigen::Matrix3d Rn = RotationFrom6D(noisy);
    EXPECT_LT((Rn.transpose() * Rn - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(Rn.determinant(), 1.0, 1e-14);
    EXPECT_LT((Rn.col(0) - noisy.head<3>().normalized()).cwiseAbs().maxCoeff(), 1e-15);
    // And axis-angle out of a matrix inverts Rodrigues.
    const Eigen::Vector3d w = RotationToAxisAngle(R);
    EXPECT_LT((AxisAngleToRotation(w) - R).cwiseAbs().maxCoeff(), 1e-13);
  }
}

// ---------------------------------------------------------------- frame_conversion.h

TEST(FrameConversionTest, IsAProperRotationWithTheDocumentedAxes) {
  const Eigen::Matrix3d R_WS = SmplxToRobotRotation();
  EXPECT_DOUBLE_EQ(R_WS.determinant(), 1.0);  // a reflection would give −1
  EXPECT_EQ(R_WS * R_WS.transpose(), Eigen::Matrix3d::Identity());
  // SMPL-X forward (+Z) is robot forward (+X); SMPL-X up (+Y) is robot up (+Z); the subject's
  // left (+X) is robot left (+Y).
  EXPECT_EQ(SmplxToRobotPosition(Eigen::Vector3d::UnitZ()), Eigen::Vector3d::UnitX());
  EXPECT_EQ(SmplxToRobotPosition(Eigen::Vector3d::UnitY()), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(SmplxToRobotPosition(Eigen::Vector3d::UnitX()), Eigen::Vector3d::UnitY());
  // An explicit point: (x, y, z)_robot = (z, x, y)_smplx.
  EXPECT_EQ(SmplxToRobotPosition(Eigen::Vector3d(0.1, -0.35, 0.02)),
            Eigen::Vector3d(0.02, 0.1, -0.35));
  EXPECT_EQ(RobotToSmplxPosition(Eigen::Vector3d(0.02, 0.1, -0.35)),
            Eigen::Vector3d(0.1, -0.35, 0.02));

  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng));
    const Eigen::Vector3d b(u(rng), u(rng), u(rng));
    // Handedness: cross products commute with the conversion (a mirror would flip the sign).
    EXPECT_LT(
        (SmplxToRobotPosition(a.cross(b)) - SmplxToRobotPosition(a).cross(SmplxToRobotPosition(b)))
            .norm(),
        1e-15);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(3 * u(rng), RandomUnit(rng)).toRotationMatrix();
    EXPECT_LT((SmplxToRobotOrientation(R) - R_WS * R * R_WS.transpose()).cwiseAbs().maxCoeff(),
              1e-15);
    EXPECT_EQ(RobotToSmplxOrientation(SmplxToRobotOrientation(R)), R);
    EXPECT_EQ(RobotToSmplxPosition(SmplxToRobotPosition(a)), a);
  }
  // A turn about SMPL-X's up axis is the same-sense turn about the robot's up axis, etc.
  for (double a : {0.3, kPi / 2, -1.1}) {
    EXPECT_LT((SmplxToRobotOrientation(RotY(a)) - RotZ(a)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((SmplxToRobotOrientation(RotZ(a)) - RotX(a)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((SmplxToRobotOrientation(RotX(a)) - RotY(a)).cwiseAbs().maxCoeff(), 1e-15);
  }
}

// ---------------------------------------------------------------- human FK

TEST(HumanFkTest, ZeroPoseIsTheConvertedRestSkeleton) {
  const SmplxSkeleton& sk = SmplxSkeleton::Neutral();
  const HumanKeypoints kp = ComputeHumanKeypoints(RestSmplxMotion(3), sk);
  ASSERT_EQ(kp.num_frames(), 3);
  ASSERT_EQ(kp.num_slots(), 55);
  EXPECT_DOUBLE_EQ(kp.fps(), 30.0);
  // Pelvis: smplx_skeleton.csv row 0 is (0.0031232605688273907, -0.3514074683189392,
  // 0.012036550790071487); in the robot frame (z, x, y), i.e. 0.35 m *below* the origin.
  const Eigen::Vector3d p_pelvis = kp.position(2, smplx_joint::kPelvis);
  EXPECT_DOUBLE_EQ(p_pelvis.x(), 0.012036550790071487);
  EXPECT_DOUBLE_EQ(p_pelvis.y(), 0.0031232605688273907);
  EXPECT_DOUBLE_EQ(p_pelvis.z(), -0.3514074683189392);
  // Left wrist row 20: (0.6701906323432922, 0.03631401062011719, -0.06068652495741844).
  const Eigen::Vector3d p_wrist = kp.position(0, smplx_joint::kLeftWrist);
  EXPECT_DOUBLE_EQ(p_wrist.x(), -0.06068652495741844);
  EXPECT_DOUBLE_EQ(p_wrist.y(), 0.6701906323432922);
  EXPECT_DOUBLE_EQ(p_wrist.z(), 0.03631401062011719);
  for (int t = 0; t < 3; ++t) {
    for (int j = 0; j < 55; ++j) {
      const Eigen::Vector3d& J = sk.rest_position(j);
      EXPECT_LT((kp.position(t, j) - Eigen::Vector3d(J.z(), J.x(), J.y())).norm(), 1e-15) << j;
      EXPECT_EQ(kp.orientation(t, j), Eigen::Matrix3d::Identity()) << j;
    }
  }
}

TEST(HumanFkTest, HandednessAndUpAndForwardInTheRobotFrame) {
  const HumanKeypoints kp = ComputeHumanKeypoints(RestSmplxMotion(1), SmplxSkeleton::Neutral());
  using namespace smplx_joint;
  // Robot +Y is the subject's left.
  EXPECT_GT(kp.position(0, kLeftWrist).y(), 0.5);
  EXPECT_LT(kp.position(0, kRightWrist).y(), -0.5);
  EXPECT_GT(kp.position(0, kLeftHip).y(), 0.0);
  EXPECT_GT(kp.position(0, kLeftHandFirst).y(), kp.position(0, kLeftWrist).y());
  // Up is +Z: head above pelvis above knees above ankles.
  EXPECT_GT(kp.position(0, kHead).z(), kp.position(0, kPelvis).z() + 0.5);
  EXPECT_GT(kp.position(0, kPelvis).z(), kp.position(0, kLeftKnee).z());
  EXPECT_GT(kp.position(0, kLeftKnee).z(), kp.position(0, kLeftAnkle).z());
  // Forward is +X: the eyes are in front of the head joint, the toes in front of the ankles.
  EXPECT_GT(kp.position(0, kLeftEye).x(), kp.position(0, kHead).x() + 0.05);
  EXPECT_GT(kp.position(0, kLeftFoot).x(), kp.position(0, kLeftAnkle).x() + 0.05);
}

TEST(HumanFkTest, TranslationShiftsEveryJointByTheConvertedTrans) {
  io::SmplxMotion m = RestSmplxMotion(2);
  m.trans.row(1) << 0.2, 1.25, -0.4;  // SMPL-X: 0.2 left, 1.25 up, 0.4 back
  const HumanKeypoints kp = ComputeHumanKeypoints(m, SmplxSkeleton::Neutral());
  const Eigen::Vector3d shift_W(-0.4, 0.2, 1.25);
  for (int j = 0; j < 55; ++j) {
    EXPECT_LT((kp.position(1, j) - kp.position(0, j) - shift_W).norm(), 1e-15) << j;
  }
}

TEST(HumanFkTest, LeftElbowFlexionMovesTheWristAsComputedByHand) {
  // Left forearm rest direction is about +X (SMPL-X). Rotating the left elbow by −90° about
  // SMPL-X +Y (axis-angle (0, −π/2, 0)) maps a local offset d = (dx, dy, dz) to (−dz, dy, dx):
  // the forearm swings forward (+Z), i.e. robot +X. In the robot frame the wrist − elbow
  // vector is then (z, x, y) of that: (dx, −dz, dy).
  const SmplxSkeleton& sk = SmplxSkeleton::Neutral();
  io::SmplxMotion m = RestSmplxMotion(1);
  SetJointPose(&m, 0, smplx_joint::kLeftElbow, Eigen::Vector3d(0, -kPi / 2, 0));
  const HumanKeypoints kp = ComputeHumanKeypoints(m, sk);
  const HumanKeypoints rest = ComputeHumanKeypoints(RestSmplxMotion(1), sk);

  // d from the CSV: left_wrist (row 20) − left_elbow (row 18).
  const double dx = 0.6701906323432922 - 0.4182038903236389;
  const double dy = 0.03631401062011719 - 0.01309278141707182;
  const double dz = -0.06068652495741844 - -0.058214444667100906;
  const Eigen::Vector3d p_EW_expected(dx, -dz, dy);
  const Eigen::Vector3d p_EW =
      kp.position(0, smplx_joint::kLeftWrist) - kp.position(0, smplx_joint::kLeftElbow);
  EXPECT_LT((p_EW - p_EW_expected).norm(), 1e-15);
  EXPECT_NEAR(p_EW.norm(), std::sqrt(dx * dx + dy * dy + dz * dz), 1e-15);  // length kept
  EXPECT_GT(p_EW.x(), 0.24);                                                // forward
  // Rest forearm pointed to robot +Y (the left): the flexion turned it by 90°.
  const Eigen::Vector3d p_EW_rest =
      rest.position(0, smplx_joint::kLeftWrist) - rest.position(0, smplx_joint::kLeftElbow);
  // cos of the turn: d · (−dz, dy, dx) / |d|² = dy² / |d|² (≈ 0: the forearm is nearly
  // perpendicular to the elbow axis).
  EXPECT_NEAR(p_EW_rest.dot(p_EW) / p_EW_rest.squaredNorm(),
              dy * dy / (dx * dx + dy * dy + dz * dz), 1e-14);
  // The elbow itself and everything not below it stay put; the fingers follow the wrist.
  EXPECT_LT(
      (kp.position(0, smplx_joint::kLeftElbow) - rest.position(0, smplx_joint::kLeftElbow)).norm(),
      1e-15);
  EXPECT_LT((kp.position(0, smplx_joint::kRightWrist) - rest.position(0, smplx_joint::kRightWrist))
                .norm(),
            1e-15);
  for (int j = 25; j < 40; ++j) {
    EXPECT_GT(kp.position(0, j).x(), rest.position(0, j).x() + 0.2) << SmplxJointName(j);
  }
  // Orientation of the forearm frame: robot-frame R_W = R_WS R_y(−π/2) R_WSᵀ = R_z(−π/2).
  EXPECT_LT((kp.orientation(0, smplx_joint::kLeftElbow) - RotZ(-kPi / 2)).cwiseAbs().maxCoeff(),
            1e-15);
  EXPECT_LT((kp.orientation(0, smplx_joint::kLeftWrist) - RotZ(-kPi / 2)).cwiseAbs().maxCoeff(),
            1e-15);
}

TEST(HumanFkTest, LeftHandGestureStaysOnTheLeft) {
  // Raise the left arm forward at the shoulder (the same −90° about SMPL-X +Y) and bend the
  // elbow up (+90° about its local Z, which takes the forearm's +X to +Y = up; the shoulder
  // turn leaves +Y alone): the hand must stay on the robot's left (+Y), in front, raised.
  io::SmplxMotion m = RestSmplxMotion(1);
  SetJointPose(&m, 0, smplx_joint::kLeftShoulder, Eigen::Vector3d(0, -kPi / 2, 0));
  SetJointPose(&m, 0, smplx_joint::kLeftElbow, Eigen::Vector3d(0, 0, kPi / 2));
  const HumanKeypoints kp = ComputeHumanKeypoints(m, SmplxSkeleton::Neutral());
  const Eigen::Vector3d p_shoulder = kp.position(0, smplx_joint::kLeftShoulder);
  const Eigen::Vector3d p_elbow = kp.position(0, smplx_joint::kLeftElbow);
  const Eigen::Vector3d p_wrist = kp.position(0, smplx_joint::kLeftWrist);
  EXPECT_GT(p_elbow.x(), p_shoulder.x() + 0.2);  // upper arm points forward
  EXPECT_GT(p_wrist.z(), p_elbow.z() + 0.2);     // forearm points up (R_z(+90°) takes +X to +Y)
  EXPECT_GT(p_wrist.y(), 0.1);                   // still on the left
  EXPECT_GT(p_elbow.y(), 0.1);
  EXPECT_LT(kp.position(0, smplx_joint::kRightWrist).y(), -0.5);
}

TEST(HumanFkTest, RootRotationOnlyKeepsBoneLengthsAndPelvis) {
  const SmplxSkeleton& sk = SmplxSkeleton::Neutral();
  io::SmplxMotion m = RestSmplxMotion(20);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> angle(0.0, kPi);
  for (int t = 0; t < 20; ++t) SetJointPose(&m, t, 0, angle(rng) * RandomUnit(rng));
  const HumanKeypoints kp = ComputeHumanKeypoints(m, sk);
  const HumanKeypoints rest = ComputeHumanKeypoints(RestSmplxMotion(1), sk);
  for (int t = 0; t < 20; ++t) {
    // SMPL-X rotates about the rest pelvis joint, so the pelvis does not move.
    EXPECT_LT((kp.position(t, 0) - rest.position(0, 0)).norm(), 1e-15);
    const Eigen::Matrix3d R_root = kp.orientation(t, 0);
    for (int j = 1; j < 55; ++j) {
      const Eigen::Vector3d bone = kp.position(t, j) - kp.position(t, SmplxParent(j));
      EXPECT_NEAR(bone.norm(), sk.bone_length(j), 1e-14);
      // The whole body turns rigidly: every joint is the rest one rotated about the pelvis.
      const Eigen::Vector3d expected =
          rest.position(0, 0) + R_root * (rest.position(0, j) - rest.position(0, 0));
      EXPECT_LT((kp.position(t, j) - expected).norm(), 1e-14);
      EXPECT_LT((kp.orientation(t, j) - R_root).cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

// KDL::Frame chain: an independent implementation of Rodrigues and frame composition.
TEST(HumanFkTest, RandomPosesMatchAKdlFrameChain) {
  const SmplxSkeleton& sk = SmplxSkeleton::Neutral();
  constexpr int kFrames = 8;
  io::SmplxMotion m = RestSmplxMotion(kFrames);
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> angle(0.0, 2.5);
  std::uniform_real_distribution<double> shift(-1.0, 1.0);
  for (int t = 0; t < kFrames; ++t) {
    for (int j = 0; j < 55; ++j) SetJointPose(&m, t, j, angle(rng) * RandomUnit(rng));
    m.trans.row(t) << shift(rng), 1.0 + shift(rng), shift(rng);
  }
  const HumanKeypoints kp = ComputeHumanKeypoints(m, sk);
  const Eigen::Matrix3d R_WS = SmplxToRobotRotation();
  for (int t = 0; t < kFrames; ++t) {
    std::vector<KDL::Frame> X_SJ(55);
    for (int j = 0; j < 55; ++j) {
      const Eigen::Vector3d w = m.poses.block<1, 3>(t, 3 * j).transpose();
      const KDL::Rotation R = KDL::Rotation::Rot(KDL::Vector(w.x(), w.y(), w.z()), w.norm());
      const int p = SmplxParent(j);
      const Eigen::Vector3d off =
          p < 0 ? sk.rest_position(j) : Eigen::Vector3d(sk.rest_position(j) - sk.rest_position(p));
      const KDL::Frame X_PJ(R, KDL::Vector(off.x(), off.y(), off.z()));
      X_SJ[j] = p < 0 ? X_PJ : X_SJ[p] * X_PJ;
      Eigen::Vector3d p_S(X_SJ[j].p.x(), X_SJ[j].p.y(), X_SJ[j].p.z());
      p_S += m.trans.row(t).transpose();
      Eigen::Matrix3d R_S;
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) R_S(a, b) = X_SJ[j].M(a, b);
      }
      EXPECT_LT((kp.position(t, j) - R_WS * p_S).norm(), 1e-12) << "t " << t << " j " << j;
      EXPECT_LT((kp.orientation(t, j) - R_WS * R_S * R_WS.transpose()).cwiseAbs().maxCoeff(), 1e-12)
          << "t " << t << " j " << j;
    }
  }
}

TEST(HumanFkTest, JointSubsetsMatchTheFullComputation) {
  io::SmplxMotion m = RestSmplxMotion(5);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(0.0, 1.5);
  for (int t = 0; t < 5; ++t) {
    for (int j = 0; j < 55; ++j) SetJointPose(&m, t, j, angle(rng) * RandomUnit(rng));
  }
  const HumanKeypoints full = ComputeHumanKeypoints(m, SmplxSkeleton::Neutral());
  const HumanKeypoints body =
      ComputeHumanKeypoints(m, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  ASSERT_EQ(body.num_slots(), 22);
  EXPECT_FALSE(body.has_joint(smplx_joint::kJaw));
  EXPECT_FALSE(body.has_joint(smplx_joint::kLeftHandFirst));
  for (int t = 0; t < 5; ++t) {
    for (int j = 0; j < 22; ++j) {
      EXPECT_EQ(body.position(t, j), full.position(t, j));
      EXPECT_EQ(body.orientation(t, j), full.orientation(t, j));
    }
  }
  EXPECT_THROW(body.position(0, smplx_joint::kLeftHandFirst), Error);
  try {
    body.position(0, 30);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("left_middle3"));
  }
  EXPECT_THROW(body.position(5, 0), Error);

  // Middle-finger tips without the rest of the hands: the chains 28→29→30 come along.
  HumanFkOptions options = HumanFkOptions::BodyOnly();
  options.extra_joints = {30, 45};
  const HumanKeypoints palm = ComputeHumanKeypoints(m, SmplxSkeleton::Neutral(), options);
  EXPECT_EQ(palm.num_slots(), 22 + 6);
  for (int j : {28, 29, 30, 43, 44, 45}) {
    ASSERT_TRUE(palm.has_joint(j)) << j;
    EXPECT_EQ(palm.position(4, j), full.position(4, j));
  }
  EXPECT_FALSE(palm.has_joint(25));
  options.extra_joints = {55};
  EXPECT_THROW(SelectHumanJoints(options), Error);

  HumanFkOptions hands_only;
  hands_only.face = false;
  const std::vector<int> joints = SelectHumanJoints(hands_only);
  EXPECT_EQ(joints.size(), 22u + 30u);
  EXPECT_EQ(std::count(joints.begin(), joints.end(), 22), 0);
}

TEST(HumanFkTest, BadInputIsRejectedWithTheMemberNamed) {
  io::SmplxMotion m = RestSmplxMotion(4);
  m.poses = Eigen::MatrixXd::Zero(4, 156);  // SMPL-H sized
  try {
    ComputeHumanKeypoints(m, SmplxSkeleton::Neutral());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("poses"));
    EXPECT_THAT(e.what(), HasSubstr("165"));
  }
  m = RestSmplxMotion(4);
  m.trans = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(ComputeHumanKeypoints(m, SmplxSkeleton::Neutral()), Error);
  m = RestSmplxMotion(4);
  m.poses(2, 7) = std::nan("");
  try {
    ComputeHumanKeypoints(m, SmplxSkeleton::Neutral());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("frame 2 column 7"));
  }
  m = RestSmplxMotion(4);
  m.fps = 0;
  EXPECT_THROW(ComputeHumanKeypoints(m, SmplxSkeleton::Neutral()), Error);
  // An empty sequence is not an error: it has no frames.
  EXPECT_EQ(ComputeHumanKeypoints(RestSmplxMotion(0), SmplxSkeleton::Neutral()).num_frames(), 0);
}

}  // namespace
}  // namespace ikeer::retarget
