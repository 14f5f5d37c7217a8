// Robot-side retargeting metrics and L1 diversity (retarget/metrics/motion_metrics.h).
// Oracles: hand-derived values (constant offsets for G_MPJPE, known overshoots for joint
// violation, known heights for contact distance, a known sliding speed for skating, the cubic
// p = a t³ whose jerk is 6a), NaN where the metric is undefined, and numpy for L1 diversity
// (the EMAGE `L1div` loop, written out).
#include "retarget/metrics/motion_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::retarget {
namespace {

using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::testing::HasSubstr;

// ---------------------------------------------------------------- G_MPJPE

TEST(GlobalMpjpeTest, ConstantOffsetsGiveTheMeanOffsetLength) {
  // K = 3 keypoints with offsets of length 0.05, 0.13 and 0 m, over T = 25 random frames:
  // G_MPJPE = (0.05 + 0.13 + 0) / 3 = 0.06; per keypoint the offsets themselves.
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d offsets[3] = {{0.03, 0.04, 0.0}, {0.0, -0.05, 0.12}, {0, 0, 0}};
  std::vector<Eigen::Vector3d> target, robot;
  for (int t = 0; t < 25; ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p(u(rng), u(rng), 1.0 + u(rng));
      target.push_back(p);
      robot.push_back(p + offsets[k]);
    }
  }
  EXPECT_NEAR(GlobalMpjpe(robot, target), 0.06, 1e-12);
  const Eigen::VectorXd per = GlobalMpjpePerKeypoint(robot, target, 3);
  ASSERT_EQ(per.size(), 3);
  EXPECT_NEAR(per[0], 0.05, 1e-12);
  EXPECT_NEAR(per[1], 0.13, 1e-12);
  EXPECT_NEAR(per[2], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(GlobalMpjpe(target, target), 0.0);
}

TEST(GlobalMpjpeTest, RejectsMismatchedEmptyAndNonFiniteInput) {
  const std::vector<Eigen::Vector3d> a(4, Eigen::Vector3d::Zero()), b(5, Eigen::Vector3d::Zero());
  EXPECT_THAT([&] { GlobalMpjpe(a, b); },
              ::testing::ThrowsMessage<Error>(HasSubstr("4 robot points but 5 target")));
  EXPECT_THAT([] { GlobalMpjpe({}, {}); }, ::testing::ThrowsMessage<Error>(HasSubstr("no points")));
  std::vector<Eigen::Vector3d> c = a;
  c[2].y() = NAN;
  EXPECT_THAT([&] { GlobalMpjpe(c, a); },
              ::testing::ThrowsMessage<Error>(HasSubstr("point 2 is not finite")));
  EXPECT_THAT([&] { GlobalMpjpePerKeypoint(a, a, 3); },
              ::testing::ThrowsMessage<Error>(HasSubstr("whole number of frames")));
}

// ---------------------------------------------------------------- joint violation

TEST(JointLimitViolationTest, HandDerivedOvershoots) {
  // 2 joints, limits [−1, 1] and [0, 2]; 4 frames. Overshoots: frame 1 joint 0 by 0.2 (1.2),
  // frame 2 joint 1 by 0.5 (−0.5) and joint 0 by 0.1 (−1.1); frames 0 and 3 inside (frame 3
  // exactly on the limits).
  Eigen::MatrixXd q(4, 2);
  q << 0.0, 1.0,   //
      1.2, 1.0,    //
      -1.1, -0.5,  //
      1.0, 2.0;
  const Eigen::VectorXd lower = Eigen::Vector2d(-1.0, 0.0), upper = Eigen::Vector2d(1.0, 2.0);
  const JointViolation v = JointLimitViolation(q, lower, upper);
  EXPECT_NEAR(v.max_rad, 0.5, 1e-15);
  EXPECT_EQ(v.worst_joint, 1);
  EXPECT_NEAR(v.mean_rad, (0.2 + 0.5 + 0.1) / 8.0, 1e-15);
  EXPECT_NEAR(v.mean_violating_rad, (0.2 + 0.5 + 0.1) / 3.0, 1e-15);
  EXPECT_EQ(v.violating_frames, 2);
  EXPECT_DOUBLE_EQ(v.frame_fraction, 0.5);

  // PHUMA's 98 % limits (scaled about zero): [−0.98, 0.98] and [0, 1.96]; frame 0 is still
  // inside, frame 3 now overshoots both joints by 0.02 and 0.04.
  const JointViolation s = JointLimitViolation(q, lower, upper, 0.98);
  EXPECT_EQ(s.violating_frames, 3);
  EXPECT_DOUBLE_EQ(s.frame_fraction, 0.75);
  EXPECT_NEAR(s.max_rad, 0.5, 1e-15);
  EXPECT_NEAR(s.mean_rad, (0.22 + 0.5 + 0.12 + 0.02 + 0.04) / 8.0, 1e-12);
}

TEST(JointLimitViolationTest, RoundingAtTheLimitIsNotAViolation) {
  // A solver clamps to the limit and the float pipeline lands 5.6e-17 rad (2 ulp) beyond it:
  // not a violating frame at the default tolerance (1e-9 rad); 1e-6 rad beyond is one.
  Eigen::MatrixXd q(3, 1);
  q << std::nextafter(0.25, 1.0), -0.25 - 5.6e-17, 0.25 + 1e-6;
  ASSERT_LT(q(1, 0), -0.25);  // representable: the overshoot is really there
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(1, -0.25);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(1, 0.25);
  const JointViolation v = JointLimitViolation(q, lo, hi);
  EXPECT_EQ(v.violating_frames, 1);
  EXPECT_NEAR(v.max_rad, 1e-6, 1e-15);
  EXPECT_NEAR(v.mean_rad, 1e-6 / 3.0, 1e-15);
  EXPECT_NEAR(v.mean_violating_rad, 1e-6, 1e-15);
  // Tolerance 0 counts every overshoot (the strict reading); a negative one is an error.
  EXPECT_EQ(JointLimitViolation(q, lo, hi, 1.0, 0.0).violating_frames, 3);
  EXPECT_THAT([&] { JointLimitViolation(q, lo, hi, 1.0, -1.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("tolerance_rad must be >= 0")));
}

TEST(JointLimitViolationTest, InsideLimitsAndBadInput) {
  const Eigen::MatrixXd q = Eigen::MatrixXd::Zero(10, 3);
  const Eigen::VectorXd lo = -Eigen::VectorXd::Ones(3), hi = Eigen::VectorXd::Ones(3);
  const JointViolation v = JointLimitViolation(q, lo, hi);
  EXPECT_EQ(v.max_rad, 0.0);
  EXPECT_EQ(v.mean_violating_rad, 0.0);
  EXPECT_EQ(v.frame_fraction, 0.0);
  EXPECT_EQ(v.worst_joint, -1);
  EXPECT_EQ(JointLimitViolation(Eigen::MatrixXd(0, 3), lo, hi).frame_fraction, 0.0);
  EXPECT_THAT([&] { JointLimitViolation(q, lo.head(2), hi); },
              ::testing::ThrowsMessage<Error>(HasSubstr("q has 3 joints, limits 2 lower")));
  EXPECT_THAT([&] { JointLimitViolation(q, hi, lo); },
              ::testing::ThrowsMessage<Error>(HasSubstr("joint 0 has lower limit")));
  Eigen::MatrixXd bad = q;
  bad(7, 1) = NAN;
  EXPECT_THAT([&] { JointLimitViolation(bad, lo, hi); },
              ::testing::ThrowsMessage<Error>(HasSubstr("frame 7, joint 1")));
}

// ---------------------------------------------------------------- feet

// Four foot points (left toe, left heel, right toe, right heel) over T frames.
Eigen::MatrixXd FootPoints(int T) { return Eigen::MatrixXd::Zero(T, 12); }

TEST(FootContactDistanceTest, MeanHeightOverHumanContactFrames) {
  // Left points at 0.01 and 0.03 m, right at 0.2 m (lifted); the human's left foot is in
  // contact on frames 0–5, the right on frames 8–9 only. Pairs: 6 frames × 2 left points
  // (mean 0.02) and 2 frames × 2 right points (0.2): (12 · 0.02 + 4 · 0.2) / 16 = 0.065.
  const int T = 10;
  Eigen::MatrixXd p = FootPoints(T);
  p.col(2).setConstant(0.01);
  p.col(5).setConstant(0.03);
  p.col(8).setConstant(0.2);
  p.col(11).setConstant(0.2);
  Eigen::MatrixXd contacts = Eigen::MatrixXd::Zero(T, 2);
  contacts.col(0).head(6).setOnes();
  contacts.col(1).tail(2).setOnes();
  const std::vector<int> point_contact = {0, 0, 1, 1};
  EXPECT_NEAR(FootContactDistance(p, point_contact, contacts), 0.065, 1e-15);
  // The ground elsewhere: |z − ground| (the left points are 0.01 and 0.01 away from 0.02).
  EXPECT_NEAR(FootContactDistance(p, point_contact, contacts, 0.02), (12 * 0.01 + 4 * 0.18) / 16.0,
              1e-15);
  // Per-point contacts (PHUMA's layout): only point 1 in contact, frame 3.
  Eigen::MatrixXd per_point = Eigen::MatrixXd::Zero(T, 4);
  per_point(3, 1) = 1.0;
  EXPECT_NEAR(FootContactDistance(p, {0, 1, 2, 3}, per_point), 0.03, 1e-15);
}

TEST(FootContactDistanceTest, NaNWithoutHumanContactAndBadInput) {
  const Eigen::MatrixXd p = FootPoints(5);
  EXPECT_TRUE(std::isnan(FootContactDistance(p, {0, 0, 1, 1}, Eigen::MatrixXd::Zero(5, 2))));
  EXPECT_THAT(
      [&] {
        FootContactDistance(p, {0, 0, 1}, Eigen::MatrixXd::Zero(5, 2));
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("4 points but 3 point_contact")));
  EXPECT_THAT(
      [&] {
        FootContactDistance(p, {0, 0, 1, 2}, Eigen::MatrixXd::Zero(5, 2));
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("point 3 names contact column 2")));
  EXPECT_THAT(
      [&] {
        FootContactDistance(p, {0, 0, 1, 1}, Eigen::MatrixXd::Zero(4, 2));
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("5 frames of points but 4")));
}

TEST(SkatingVelocityTest, KnownSlidingSpeedOnTheGround) {
  // The left points slide at 0.2 m/s along (0.6, 0.8) at z = 0.001 (on the ground); the right
  // points are lifted (z = 0.05) and move fast, which must not count. fps 50.
  const int T = 40;
  const double fps = 50.0;
  Eigen::MatrixXd p = FootPoints(T);
  for (int t = 0; t < T; ++t) {
    for (const int point : {0, 1}) {
      p(t, 3 * point + 0) = 0.6 * 0.2 * t / fps + point * 0.1;
      p(t, 3 * point + 1) = 0.8 * 0.2 * t / fps;
      p(t, 3 * point + 2) = 0.001;
    }
    for (const int point : {2, 3}) {
      p(t, 3 * point + 0) = 3.0 * t / fps;
      p(t, 3 * point + 2) = 0.05;
    }
  }
  EXPECT_NEAR(SkatingVelocity(p, fps), 0.2, 1e-12);
  // Vertical motion is not skating: the same, with the sliding points bobbing within the band.
  for (int t = 0; t < T; ++t) p(t, 2) = 0.001 + 0.001 * (t % 2);
  EXPECT_NEAR(SkatingVelocity(p, fps), 0.2, 1e-12);
  // A point planted still is on the ground at speed 0: mean of 0.2 (two points) and 0.
  p.block(0, 6, T, 3).setZero();
  EXPECT_NEAR(SkatingVelocity(p, fps), (2 * 0.2 + 0.0) / 3.0, 1e-12);
}

TEST(SkatingVelocityTest, ContactIsTestedAtTheStartOfEachStep) {
  // One point: x = 0, 0.01, 0.03, 0.33 m; on the ground at frames 0, 1 and 3, in the air at 2.
  // Steps counted: 0→1 (0.3 m/s) and 1→2 (0.6 m/s), whose first frames are on the ground; not
  // 2→3 (9 m/s), which lands. Mean 0.45.
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(4, 3);
  p.col(0) << 0.0, 0.01, 0.03, 0.33;
  p(2, 2) = 0.5;
  EXPECT_NEAR(SkatingVelocity(p, 30.0), 0.45, 1e-12);
}

TEST(SkatingVelocityTest, NaNWhenNeverOnTheGroundNeverZero) {
  Eigen::MatrixXd p = FootPoints(30);
  for (int point = 0; point < 4; ++point) p.col(3 * point + 2).setConstant(0.01);  // 1 cm up
  const double v = SkatingVelocity(p, 30.0);
  EXPECT_TRUE(std::isnan(v)) << v;
  // With a 2 cm band the same feet count as grounded (and still): 0.
  EXPECT_EQ(SkatingVelocity(p, 30.0, 0.0, 0.02), 0.0);
  // A single frame has no step.
  EXPECT_TRUE(std::isnan(SkatingVelocity(FootPoints(1), 30.0)));
  EXPECT_THAT([&] { SkatingVelocity(p, 0.0); }, ::testing::ThrowsMessage<Error>(HasSubstr("fps")));
  EXPECT_THAT([&] { SkatingVelocity(Eigen::MatrixXd::Zero(3, 4), 30.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("3 columns each")));
}

// ---------------------------------------------------------------- jerk

TEST(JerkTest, CubicTrajectoryHasJerkSixA) {
  // p(t) = p0 + a t³ (t = frame / fps): the third forward difference is exactly 6 a h³, so the
  // jerk is ‖6 a‖ at every frame. Two effectors with different a; the mean is over both.
  for (const double fps : {30.0, 50.0}) {
    const int T = 40;
    const Eigen::Vector3d a0(0.5, -1.0, 2.0), a1(0.0, 0.3, 0.0);
    Eigen::MatrixXd p(T, 6);
    for (int f = 0; f < T; ++f) {
      const double t = f / fps;
      p.block<1, 3>(f, 0) = (Eigen::Vector3d(1, 2, 3) + a0 * t * t * t).transpose();
      p.block<1, 3>(f, 3) = (a1 * t * t * t).transpose();
    }
    EXPECT_NEAR(Jerk(p, fps), (6 * a0.norm() + 6 * a1.norm()) / 2, 1e-6) << fps;
    EXPECT_NEAR(Jerk(p.leftCols(3), fps), 6 * a0.norm(), 1e-6) << fps;
  }
}

TEST(JerkTest, QuadraticHasNoJerkAndShortIsNaN) {
  Eigen::MatrixXd p(10, 3);
  for (int f = 0; f < 10; ++f) p.row(f) = Eigen::RowVector3d(f * f * 0.01, -f * 0.2, 1.0);
  EXPECT_NEAR(Jerk(p, 30.0), 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(Jerk(p.topRows(3), 30.0)));
  EXPECT_FALSE(std::isnan(Jerk(p.topRows(4), 30.0)));
}

// ---------------------------------------------------------------- holosoma feasibility

TEST(PenetrationTest, DurationDepthAndMaxByHand) {
  // 5 frames: depths 0 (touching), 0.02, 0.005 (within the 1 cm tolerance), 0.04, −0.1 (gap).
  const PenetrationSummary s = SummarizePenetration({0.0, 0.02, 0.005, 0.04, -0.1});
  EXPECT_EQ(s.frames, 2);
  EXPECT_DOUBLE_EQ(s.duration, 0.4);
  EXPECT_NEAR(s.depth_m, 0.03, 1e-15);
  EXPECT_DOUBLE_EQ(s.max_m, 0.04);
  const PenetrationSummary none = SummarizePenetration({-0.1, 0.004});
  EXPECT_EQ(none.frames, 0);
  EXPECT_EQ(none.duration, 0.0);
  EXPECT_TRUE(std::isnan(none.depth_m));  // undefined, never 0
  EXPECT_DOUBLE_EQ(none.max_m, 0.004);
  EXPECT_EQ(SummarizePenetration({}).duration, 0.0);
  EXPECT_THAT(
      [] {
        SummarizePenetration({0.0, NAN});
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("frame 1 is NaN")));
}

TEST(FootSlidingTest, ContactFramesWithAToeStepOverOneCentimetre) {
  // Two feet, 5 frames. Left toe steps 0, 0.02, 0.005, 0.03 (m per frame, along x); right toe
  // still. Left in contact on frames 0-2, right on frames 3-4: contact frames 0..4 (5); sliding
  // on frame 1 (left, 2 cm) only — frame 3's 3 cm step is the left foot's, not in contact.
  Eigen::MatrixXd toes = Eigen::MatrixXd::Zero(5, 6);
  const double x[] = {0.0, 0.02, 0.025, 0.055, 0.055};
  for (int t = 0; t < 5; ++t) toes(t, 0) = x[t];
  Eigen::MatrixXd contacts = Eigen::MatrixXd::Zero(5, 2);
  contacts.block(0, 0, 3, 1).setOnes();
  contacts.block(3, 1, 2, 1).setOnes();
  EXPECT_DOUBLE_EQ(FootSlidingDuration(toes, contacts), 1.0 / 5.0);
  // Vertical motion is not sliding.
  Eigen::MatrixXd lift = Eigen::MatrixXd::Zero(5, 6);
  for (int t = 0; t < 5; ++t) lift(t, 2) = 0.1 * t;
  EXPECT_EQ(FootSlidingDuration(lift, Eigen::MatrixXd::Ones(5, 2)), 0.0);
  EXPECT_TRUE(std::isnan(FootSlidingDuration(toes, Eigen::MatrixXd::Zero(5, 2))));
  EXPECT_THAT([&] { FootSlidingDuration(toes, Eigen::MatrixXd::Ones(4, 2)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("contacts are 4 x 2")));
}

TEST(ContactPreservationTest, EveryContactFootWithinTwoCentimetres) {
  // Lowest sole heights per frame (left, right); contacts: frame 0 both (0.01, 0.03: the right
  // is 3 cm up -> lost), frame 1 left only (0.015 -> kept; the right's 0.5 does not count),
  // frame 2 none (not counted), frame 3 right (−0.01, below the floor -> touching).
  Eigen::MatrixXd z(4, 2), c(4, 2);
  z << 0.01, 0.03, 0.015, 0.5, 0.3, 0.3, 0.2, -0.01;
  c << 1, 1, 1, 0, 0, 0, 0, 1;
  EXPECT_DOUBLE_EQ(ContactPreservation(z, c), 2.0 / 3.0);
  EXPECT_TRUE(std::isnan(ContactPreservation(z, Eigen::MatrixXd::Zero(4, 2))));
}

// ---------------------------------------------------------------- L1 diversity

TEST(L1DiversityTest, HandValueAndNumpyCorpus) {
  Eigen::MatrixXd x(2, 1);
  x << 0.0, 2.0;  // mean 1: S = 2, T = 2
  EXPECT_DOUBLE_EQ(L1DiversitySum(x), 2.0);

  // The EMAGE L1div loop in numpy over three random sequences of different lengths.
  ScratchDir dir("l1div");
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0.0, 0.3);
  L1DiversityAccumulator acc, other;
  EXPECT_TRUE(std::isnan(acc.Corpus()));
  std::string args;
  for (int s = 0; s < 3; ++s) {
    Eigen::MatrixXd X(40 + 25 * s, 165);
    for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = g(rng) + (i % 7);
    const std::string path = (dir / ("x" + std::to_string(s) + ".txt")).string();
    std::ofstream out(path);
    out.precision(17);
    for (Eigen::Index r = 0; r < X.rows(); ++r) {
      for (Eigen::Index c = 0; c < X.cols(); ++c) out << (c ? " " : "") << X(r, c);
      out << "\n";
    }
    (s == 2 ? other : acc).Add(X);
    args += path + " ";
  }
  acc.Merge(other);
  EXPECT_EQ(acc.frames(), 40 + 65 + 90);
  const auto r = RunPython(R"py(
import sys, numpy as np
counter, total = 0, 0.0
for path in sys.argv[1:]:
    results = np.loadtxt(path)
    counter += results.shape[0]
    mean = np.mean(results, 0)
    for i in range(results.shape[0]):
        results[i, :] = abs(results[i, :] - mean)
    total += np.sum(results)
print(repr(total / counter))
)py",
                           args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double expected = std::stod(r.output);
  EXPECT_NEAR(acc.Corpus(), expected, 1e-9 * expected);
}

}  // namespace
}  // namespace ikeer::retarget
