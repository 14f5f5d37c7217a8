// Grounded contact: the ramped contact weights (contact_weights.h) and the grounded foot
// targets (retarget_targets.h). Oracles: properties of the ramp (bounded step, full weight
// inside long contacts, none inside long swings), the robot's own sole geometry by forward
// kinematics at the calibration pose (sole points on z = 0 and level), and the human's yaw.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/contact_weights.h"
#include "retarget/ground_contact.h"
#include "retarget/human_fk.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::G1;
using ikeer::testing::G1Map;

using ikeer::testing::SourceDir;

// Random contacts with runs of 1..40 frames: the per-frame weight never steps by more than
// 1 / (r + 1), lies in [0, 1], is 0 on every frame off contact (the ramp lies inside the
// contact, so a lifting foot is not pressed to the floor), 1 deeper than r frames inside a
// contact, and r = 0 gives the binary contacts back.
TEST(ContactWeightsTest, RampLiesInsideTheContactAndKeepsLongContactsWhole) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> run(1, 40);
  const int T = 600;
  Eigen::MatrixXd c(T, 2);
  for (int side = 0; side < 2; ++side) {
    double v = side;
    for (int t = 0; t < T;) {
      const int n = run(rng);
      for (int i = 0; i < n && t < T; ++i, ++t) c(t, side) = v;
      v = 1.0 - v;
    }
  }
  const int r = ContactRampHalfWidth(0.2, 30.0);
  EXPECT_EQ(r, 3);
  const Eigen::MatrixXd w = RampContactWeights(c, r);
  ASSERT_EQ(w.rows(), T);
  int flips = 0;
  for (int side = 0; side < 2; ++side) {
    for (int t = 0; t < T; ++t) {
      EXPECT_GE(w(t, side), 0.0);
      EXPECT_LE(w(t, side), 1.0);
      if (c(t, side) < 0.5) {
        EXPECT_EQ(w(t, side), 0.0) << t;
      }
      if (t + 1 < T) {
        EXPECT_LE(std::abs(w(t + 1, side) - w(t, side)), 1.0 / (r + 1) + 1e-12) << t;
        if (c(t + 1, side) != c(t, side)) ++flips;
      }
      bool all_on = true;
      for (int d = -r; d <= r; ++d) all_on = all_on && c(std::clamp(t + d, 0, T - 1), side) > 0.5;
      if (all_on) {
        EXPECT_DOUBLE_EQ(w(t, side), 1.0);
      }
    }
  }
  EXPECT_GT(flips, 20);  // the fixture does flip
  EXPECT_EQ(RampContactWeights(c, 0), c);
  EXPECT_THROW(RampContactWeights(c, -1), Error);
  EXPECT_THROW(ContactRampHalfWidth(-0.1, 30.0), Error);
}

// Hand-derived: a contact on frames 10..19 of 30 with r = 3 ramps 1/4, 2/4, 3/4 in and out;
// a contact running to the sequence's end keeps its full weight there (the end is no lift).
TEST(ContactWeightsTest, HandDerivedRamp) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(30, 1);
  for (int t = 10; t < 20; ++t) c(t, 0) = 1.0;
  for (int t = 26; t < 30; ++t) c(t, 0) = 1.0;
  const Eigen::MatrixXd w = RampContactWeights(c, 3);
  const double want[30] = {0, 0, 0,    0,   0,    0, 0, 0, 0, 0, 0.25, 0.5,  0.75, 1,    1,
                           1, 1, 0.75, 0.5, 0.25, 0, 0, 0, 0, 0, 0,    0.25, 0.5,  0.75, 1};
  for (int t = 0; t < 30; ++t) EXPECT_DOUBLE_EQ(w(t, 0), want[t]) << t;
}

// The ankle keypoint's sole points (robot.yaml contact points) in its rotation link's frame,
// from FK at the calibration pose (the position point is that link's origin).
std::vector<Eigen::Vector3d> SoleInAnkleFrame(const Keypoint& kp) {
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity().eval(),
                    G1Map().calibration_q(), &data);
  std::vector<Eigen::Vector3d> out;
  for (int p : G1().feet[static_cast<size_t>(kp.foot)].contact_points) {
    const RobotModel::Point& point = G1().model.point(p);
    const Eigen::Vector3d p_WS =
        TransformPoint(data.X_WB[static_cast<size_t>(point.body)], point.p_BP);
    out.push_back(kp.R_WF_calib.transpose() * (p_WS - kp.p_WP_calib));
  }
  return out;
}

// A speaker standing on both feet, turned 0.5 rad, bobbing 3 cm, with the left ankle rolled
// −12° and the right pitched 10° (the human ankle on real capture): with grounded contact the
// robot foot placed at each ankle target has every sole point on the floor (within 2 mm) and
// the foot heads where the human's does; without it, the rolled ankle's sole goes through the
// floor (so the test can fail).
TEST(GroundedContactTest, PlantedFeetRestLevelOnTheFloorWithTheHumansYaw) {
  const KeypointMap& map = G1Map();
  const int T = 30;
  io::SmplxMotion motion;
  motion.fps = 30.0;
  motion.poses = Eigen::MatrixXd::Zero(T, 165);
  motion.trans = Eigen::MatrixXd::Zero(T, 3);
  motion.betas = Eigen::VectorXd::Zero(300);
  for (int t = 0; t < T; ++t) {
    motion.poses.block<1, 3>(t, 0) << 0.0, 0.5, 0.0;        // yaw (SMPL-X y is up)
    motion.poses.block<1, 3>(t, 3 * 7) << 0.0, 0.0, -0.21;  // left ankle roll (about forward z)
    motion.poses.block<1, 3>(t, 3 * 8) << 0.17, 0.0, 0.0;   // right ankle pitch
    motion.trans(t, 1) = 0.03 * std::sin(0.4 * t);          // bob
  }
  const HumanKeypoints human =
      ComputeHumanKeypoints(motion, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  FootContacts contacts = DetectFootContacts(human);
  contacts.contacts.setOnes();  // both feet planted throughout
  const HumanScaling scaling = ComputeHumanScaling(map, human.skeleton());
  const RetargetTargets grounded = ComputeRetargetTargets(map, scaling, human, contacts);
  TargetOptions off;
  off.ground_feet = false;
  const RetargetTargets raw = ComputeRetargetTargets(map, scaling, human, contacts, off);

  double worst_raw = 0.0;
  for (const std::string name : {"left_ankle", "right_ankle"}) {
    const int k = map.KeypointIndex(name);
    const Keypoint& kp = map.keypoint(k);
    const std::vector<Eigen::Vector3d> sole = SoleInAnkleFrame(kp);
    ASSERT_GE(sole.size(), 2u);
    for (int t = 0; t < T; ++t) {
      for (const Eigen::Vector3d& p_FS : sole) {
        const double z = (grounded.position(t, k) + grounded.rotation(t, k) * p_FS).z();
        EXPECT_NEAR(z, 0.0, 0.002) << name << " frame " << t;
        const double z_raw = (raw.position(t, k) + raw.rotation(t, k) * p_FS).z();
        worst_raw = std::max(worst_raw, std::abs(z_raw));
      }
      // Heading: the human's 0.5 rad turn (the calibration foot points along +x).
      const Eigen::Vector3d x =
          grounded.rotation(t, k) * kp.R_WF_calib.transpose() * Eigen::Vector3d::UnitX();
      EXPECT_NEAR(std::atan2(x.y(), x.x()), 0.5, 1e-9) << name;
      // x, y stay the scaled human's.
      EXPECT_NEAR(grounded.position(t, k).x(), raw.position(t, k).x(), 1e-12);
      EXPECT_NEAR(grounded.position(t, k).y(), raw.position(t, k).y(), 1e-12);
    }
  }
  EXPECT_GT(worst_raw, 0.01);
}

// Lift-off: the human's left ankle hovers (its knee bent 0.3 rad) on its contact frames while
// the right foot stands; the left foot is labelled planted for 20 frames, then not. Grounding
// puts the planted left sole on the floor; switching it off at once would make the target
// jump by the hover in one frame; the ramp spreads it over four (r = 3 at 30 fps), all of
// them on the left foot's last contact frames.
TEST(GroundedContactTest, TargetsMoveContinuouslyAcrossAContactChange) {
  const KeypointMap& map = G1Map();
  const int T = 40;
  io::SmplxMotion motion;
  motion.fps = 30.0;
  motion.poses = Eigen::MatrixXd::Zero(T, 165);
  motion.trans = Eigen::MatrixXd::Zero(T, 3);
  motion.betas = Eigen::VectorXd::Zero(300);
  for (int t = 0; t < T; ++t) motion.poses(t, 3 * 4) = 0.3;  // left knee (SMPL-X x: pitch)
  const HumanKeypoints human =
      ComputeHumanKeypoints(motion, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  FootContacts contacts = DetectFootContacts(human);
  contacts.contacts.setOnes();
  for (int t = 20; t < T; ++t) contacts.contacts(t, 0) = 0.0;  // the left foot lifts at 20
  const HumanScaling scaling = ComputeHumanScaling(map, human.skeleton());
  const RetargetTargets targets = ComputeRetargetTargets(map, scaling, human, contacts);
  TargetOptions step;
  step.contact_ramp_s = 0.0;
  const RetargetTargets switched = ComputeRetargetTargets(map, scaling, human, contacts, step);
  const int k = map.KeypointIndex("left_ankle");
  const double gap = switched.position(T - 1, k).z() - switched.position(0, k).z();
  ASSERT_GT(gap, 0.01);  // the switch jumps by the hover
  double worst_step = 0.0, switched_step = 0.0;
  for (int t = 0; t + 1 < T; ++t) {
    worst_step =
        std::max(worst_step, std::abs(targets.position(t + 1, k).z() - targets.position(t, k).z()));
    switched_step = std::max(
        switched_step, std::abs(switched.position(t + 1, k).z() - switched.position(t, k).z()));
  }
  EXPECT_NEAR(switched_step, gap, 1e-9);
  EXPECT_LE(worst_step, gap / 4.0 + 1e-9);  // r = 3 at 30 fps: four steps of ramp
  // Off contact the target is the human's (not pressed towards the floor).
  for (int t = 20; t < T; ++t) {
    EXPECT_NEAR(targets.position(t, k).z(), switched.position(t, k).z(), 1e-12) << t;
  }
}

}  // namespace
}  // namespace ikeer::retarget
