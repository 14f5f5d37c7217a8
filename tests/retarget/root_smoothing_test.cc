// The inherited root orientation, low-passed (root_smoothing.h). Oracles: a turn at a
// constant rate about one axis is a linear signal, which a symmetric window leaves exactly
// where it is (the normalised sum of q(θ − δ) and q(θ + δ) is q(θ)); a ±0.5° alternating wobble
// on top of it (marker jitter) is cut; h = 0 is the identity.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "io/error.h"
#include "retarget/root_smoothing.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {
namespace {

HumanKeypoints Turning(int T, double rate, double wobble) {
  HumanKeypoints h(30.0, T, SmplxSkeleton::Neutral(), {0});
  for (int t = 0; t < T; ++t) {
    const double roll = (t % 2 == 0 ? 1.0 : -1.0) * wobble;
    h.mutable_orientation(t, 0) = (Eigen::AngleAxisd(rate * t, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
  }
  return h;
}

double Angle(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

TEST(RootSmoothingTest, KeepsASteadyTurnAndCutsJitter) {
  const int T = 40;
  const int h = RootSmoothingHalfWidth(0.2, 30.0);
  EXPECT_EQ(h, 3);
  const HumanKeypoints steady = Turning(T, 0.02, 0.0);
  const std::vector<Eigen::Matrix3d> s = SmoothRootOrientation(steady, 0, h);
  ASSERT_EQ(s.size(), static_cast<size_t>(T));
  for (int t = h; t + h < T; ++t) EXPECT_LT(Angle(s[t], steady.orientation(t, 0)), 1e-12) << t;

  const double wobble = 0.5 * M_PI / 180.0;
  const HumanKeypoints jittery = Turning(T, 0.02, wobble);
  const std::vector<Eigen::Matrix3d> j = SmoothRootOrientation(jittery, 0, h);
  for (int t = h; t + h < T; ++t) {
    // Triangular weights over 7 frames: the alternating part keeps 1/4 of its amplitude at most.
    EXPECT_LT(Angle(j[t], steady.orientation(t, 0)), 0.26 * wobble) << t;
    EXPECT_GT(Angle(jittery.orientation(t, 0), steady.orientation(t, 0)), 0.99 * wobble);
  }
  const std::vector<Eigen::Matrix3d> same = SmoothRootOrientation(jittery, 0, 0);
  for (int t = 0; t < T; ++t) EXPECT_EQ(same[t], jittery.orientation(t, 0));
  EXPECT_THROW(RootSmoothingHalfWidth(-1.0, 30.0), Error);
}

}  // namespace
}  // namespace ikeer::retarget
