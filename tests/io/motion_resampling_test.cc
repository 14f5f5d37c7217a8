// Tests of io/motion_resampling: the time grid against hand-counted frames; slerp against a
// hand-derived midpoint; and the round trip 120 -> 30 -> 120 fps of a smooth motion, judged on
// the joint positions of human FK (retarget/human_fk) and on BVH-style global frames.
#include "io/motion_resampling.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "io/error.h"
#include "retarget/human_fk.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::io {
namespace {

TEST(MotionResamplingTest, GridKeepsTheSpanWithoutExtrapolating) {
  // 120 -> 30: every 4th frame; 1200 frames (0..1199) -> 300 frames (source 0..1196).
  const std::vector<ResampleStep> down = ResampleGrid(1200, 120, 30);
  ASSERT_EQ(down.size(), 300u);
  for (size_t k = 0; k < down.size(); ++k) {
    EXPECT_EQ(down[k].i0, static_cast<int>(4 * k));
    EXPECT_EQ(down[k].alpha, 0.0);
  }
  // 30 -> 120: 300 frames -> 1197; frame 5 is a quarter of the way from frame 1 to frame 2.
  const std::vector<ResampleStep> up = ResampleGrid(300, 30, 120);
  ASSERT_EQ(up.size(), 1197u);
  EXPECT_EQ(up[5].i0, 1);
  EXPECT_DOUBLE_EQ(up[5].alpha, 0.25);
  EXPECT_EQ(up.back().i0, 299);
  EXPECT_EQ(up.back().alpha, 0.0);
  // A rate that does not divide: 100 -> 30 over 1 s (101 frames) gives frames at k/30 s.
  const std::vector<ResampleStep> odd = ResampleGrid(101, 100, 30);
  ASSERT_EQ(odd.size(), 31u);
  EXPECT_EQ(odd[1].i0, 3);
  EXPECT_NEAR(odd[1].alpha, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(ResampleGrid(1, 120, 30).size(), 1u);
  EXPECT_TRUE(ResampleGrid(0, 120, 30).empty());
  EXPECT_THROW(ResampleGrid(10, 0, 30), Error);
  EXPECT_THROW(ResampleGrid(10, 30, -1), Error);
}

TEST(MotionResamplingTest, SlerpsRotationsAndLerpsTranslations) {
  SmplxMotion m;
  m.fps = 10;
  m.poses = Eigen::MatrixXd::Zero(2, 165);
  m.trans = Eigen::MatrixXd::Zero(2, 3);
  m.poses(1, 2) = M_PI / 2;      // root: 90 deg about z
  m.poses(0, 3 * 5 + 0) = 3.0;   // right_knee: 3 rad about +x, then -3 rad:
  m.poses(1, 3 * 5 + 0) = -3.0;  // the short way round is through pi, not through 0
  m.trans.row(1) << 1, 2, 3;
  const SmplxMotion r = ResampleMotion(m, 20);
  ASSERT_EQ(r.frames(), 3);
  EXPECT_EQ(r.fps, 20);
  EXPECT_LT((r.poses.row(1).head<3>() - Eigen::RowVector3d(0, 0, M_PI / 4)).norm(), 1e-12);
  EXPECT_NEAR(r.poses.row(1).segment<3>(15).norm(), M_PI, 1e-9);
  EXPECT_LT((r.trans.row(1) - Eigen::RowVector3d(0.5, 1, 1.5)).norm(), 1e-12);
  EXPECT_EQ(r.poses.row(2), m.poses.row(1));  // on a source frame: copied exactly
  EXPECT_EQ(ResampleMotion(m, 10).poses, m.poses);
}

// A smooth 10 s motion at 120 fps (every joint swinging ±0.25 rad at 0.1-0.5 Hz, like slow
// co-speech gesture; a walking root),
// down to 30 fps and back: every joint within 1 mm of the original.
TEST(MotionResamplingTest, RoundTrip120To30To120KeepsJointsWithinAMillimetre) {
  const int T = 1200;
  SmplxMotion m;
  m.fps = 120;
  m.poses = Eigen::MatrixXd::Zero(T, 165);
  m.trans = Eigen::MatrixXd::Zero(T, 3);
  for (int t = 0; t < T; ++t) {
    const double s = t / 120.0;
    for (int j = 0; j < 55; ++j) {
      for (int a = 0; a < 3; ++a) {
        const double f = 0.1 + 0.02 * ((7 * j + 3 * a) % 21);  // 0.1 .. 0.5 Hz
        m.poses(t, 3 * j + a) = 0.25 * std::sin(2 * M_PI * f * s + j + 2 * a);
      }
    }
    m.poses(t, 1) += 0.3 * s;  // the root turning slowly
    m.trans.row(t) << 0.8 * s, 0.02 * std::sin(2 * M_PI * 1.0 * s), 0.1 * std::sin(0.5 * s);
  }
  const SmplxMotion down = ResampleMotion(m, 30);
  ASSERT_EQ(down.frames(), 300);
  const SmplxMotion back = ResampleMotion(down, 120);
  ASSERT_EQ(back.frames(), 1197);
  const retarget::SmplxSkeleton& sk = retarget::SmplxSkeleton::Neutral();
  const retarget::HumanKeypoints a = retarget::ComputeHumanKeypoints(m, sk, {});
  const retarget::HumanKeypoints b = retarget::ComputeHumanKeypoints(back, sk, {});
  double worst = 0;
  for (int t = 0; t < back.frames(); ++t) {
    for (int j : a.joints()) worst = std::max(worst, (a.position(t, j) - b.position(t, j)).norm());
  }
  std::printf("SMPL-X 120 -> 30 -> 120 fps: worst joint error %.3f mm over %d frames\n",
              1000 * worst, back.frames());
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(worst, 1e-6);  // it did interpolate

  // The same on global joint frames (the BVH record): FK output resampled directly.
  JointMotion g;
  g.fps = 120;
  g.num_frames = T;
  for (int j : a.joints()) {
    g.names.push_back(std::string(retarget::SmplxJointName(j)));
    g.parents.push_back(retarget::SmplxParent(j));
  }
  for (int t = 0; t < T; ++t) {
    for (int j : a.joints()) {
      g.p_WJ.push_back(a.position(t, j));
      g.R_WJ.push_back(a.orientation(t, j));
    }
  }
  const JointMotion g2 = ResampleMotion(ResampleMotion(g, 30), 120);
  ASSERT_EQ(g2.num_frames, 1197);
  double worst_g = 0, worst_R = 0;
  for (int t = 0; t < g2.num_frames; ++t) {
    for (int j = 0; j < g.num_joints(); ++j) {
      worst_g = std::max(worst_g, (g.position(t, j) - g2.position(t, j)).norm());
      worst_R = std::max(worst_R, std::abs(g2.orientation(t, j).determinant() - 1.0));
    }
  }
  std::printf("joint frames 120 -> 30 -> 120 fps: worst joint error %.3f mm\n", 1000 * worst_g);
  EXPECT_LT(worst_g, 1e-3);
  EXPECT_LT(worst_R, 1e-12);
}

}  // namespace
}  // namespace ikeer::io
