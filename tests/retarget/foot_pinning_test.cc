// Planted feet held still (foot_pinning.h). Oracles: hand-built targets whose left ankle drifts
// 1 cm per frame and turns 0.01 rad per frame while planted — the pinned targets are the
// plant's mean position and heading (computed here from the drift's arithmetic), untouched
// more than r frames away from every plant, in between on the ramp; a one-frame flicker of the
// label is one plant, a real step two.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/foot_pinning.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::G1;
using ikeer::testing::G1Map;

using ikeer::testing::SourceDir;

double Heading(const Eigen::Matrix3d& R, const Keypoint& kp) {
  const Eigen::Vector3d x = (R * kp.R_WF_calib.transpose()).col(0);
  return std::atan2(x.y(), x.x());
}

// Targets whose left ankle moves along x by `step` and turns by `turn` per frame.
RetargetTargets Drifting(const KeypointMap& map, int T, double step, double turn) {
  RetargetTargets out(30.0, T, map.num_keypoints());
  const int k = map.KeypointIndex("left_ankle");
  const Keypoint& kp = map.keypoint(k);
  for (int t = 0; t < T; ++t) {
    out.mutable_position(t, k) = Eigen::Vector3d(step * t, 0.1, 0.05);
    out.mutable_rotation(t, k) =
        Eigen::AngleAxisd(turn * t, Eigen::Vector3d::UnitZ()).toRotationMatrix() * kp.R_WF_calib;
  }
  return out;
}

TEST(FootPinningTest, PlantedFootHoldsThePlantsMeanAndFadesOutInTheAir) {
  const KeypointMap& map = G1Map();
  const int T = 40, r = 3;
  const int k = map.KeypointIndex("left_ankle");
  const Keypoint& kp = map.keypoint(k);
  Eigen::MatrixXd contacts = Eigen::MatrixXd::Zero(T, 2);
  for (int t = 10; t < 20; ++t) contacts(t, 0) = 1.0;  // left planted on 10..19
  const RetargetTargets raw = Drifting(map, T, 0.01, 0.01);
  RetargetTargets pinned = raw;
  PinPlantedFeet(map, contacts, r, &pinned);

  const double mean_x = 0.01 * 14.5;  // frames 10..19
  const double mean_psi = 0.01 * 14.5;
  for (int t = 0; t < T; ++t) {
    const int d = t < 10 ? 10 - t : (t > 19 ? t - 19 : 0);
    const double v = d > r ? 0.0 : 1.0 - d / (r + 1.0);
    const double want_x = (1.0 - v) * 0.01 * t + v * mean_x;
    EXPECT_NEAR(pinned.position(t, k).x(), want_x, 1e-12) << t;
    EXPECT_NEAR(pinned.position(t, k).y(), 0.1, 1e-12);
    EXPECT_EQ(pinned.position(t, k).z(), raw.position(t, k).z());  // heights are grounding's
    const double psi = 0.01 * t;
    EXPECT_NEAR(Heading(pinned.rotation(t, k), kp), psi + v * (mean_psi - psi), 1e-9) << t;
    // The foot stays level (only turned about z).
    EXPECT_NEAR((pinned.rotation(t, k) * kp.R_WF_calib.transpose())(2, 2), 1.0, 1e-12);
  }
  // The right foot (never planted) and the other keypoints are untouched.
  const int kr = map.KeypointIndex("right_ankle");
  for (int t = 0; t < T; ++t) EXPECT_EQ(pinned.position(t, kr), raw.position(t, kr));
  // Inside the plant the foot does not move at all: what the skating metric counts.
  for (int t = 10; t + 1 < 20; ++t) {
    EXPECT_NEAR((pinned.position(t + 1, k) - pinned.position(t, k)).norm(), 0.0, 1e-12);
  }
}

TEST(FootPinningTest, AFlickerIsOnePlantAStepIsTwo) {
  const KeypointMap& map = G1Map();
  const int T = 60, r = 3;
  Eigen::MatrixXd contacts = Eigen::MatrixXd::Zero(T, 2);
  for (int t = 5; t < 20; ++t) contacts(t, 0) = 1.0;
  for (int t = 21; t < 35; ++t) contacts(t, 0) = 1.0;  // frame 20 flickers off
  // Still foot (1 mm jitter): one plant across the flicker.
  const RetargetTargets still = Drifting(map, T, 0.0001, 0.0);
  std::vector<FootPlant> plants = FindFootPlants(map, still, contacts, r);
  ASSERT_EQ(plants.size(), 1u);
  EXPECT_EQ(plants[0].side, 0);
  EXPECT_EQ(plants[0].begin, 5);
  EXPECT_EQ(plants[0].end, 35);
  RetargetTargets pinned = still;
  PinPlantedFeet(map, contacts, r, &pinned);
  const int k = map.KeypointIndex("left_ankle");
  EXPECT_NEAR(pinned.position(20, k).x(), pinned.position(5, k).x(), 1e-12);
  // A foot that moved 10 cm between the two runs made a step: two plants.
  const RetargetTargets stepping = Drifting(map, T, 0.005, 0.0);
  plants = FindFootPlants(map, stepping, contacts, r);
  ASSERT_EQ(plants.size(), 2u);
  EXPECT_EQ(plants[1].begin, 21);

  Eigen::MatrixXd wrong = Eigen::MatrixXd::Zero(T - 1, 2);
  EXPECT_THROW(PinPlantedFeet(map, wrong, r, &pinned), Error);
}

}  // namespace
}  // namespace ikeer::retarget
