// What hangs off the keypoint map: the derived orientation offsets, human -> robot chain
// scaling, the per-frame targets and the human foot contacts / ground (its loading:
// keypoint_map_test.cc). Oracles: hand-derived values (URDF joint origins read through urdfdom,
// not through RobotModel; rotations worked out on paper), properties of the construction
// (segment lengths, sole heights) and synthetic trajectories with known contacts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/g1_fixture.h"
#include "common/rest_motion.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/frame_conversion.h"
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
using ikeer::testing::ReadTextFile;
using ikeer::testing::RestSmplxMotion;
using ikeer::testing::ScratchDir;
using ikeer::testing::SourceDir;
using ikeer::testing::WriteTextFile;

std::filesystem::path MapYaml() { return SourceDir() / "configs/keypoint_maps/g1_smplx.yaml"; }

// The targets as built before grounding (retarget_targets.h): these tests check the
// calibration, scaling and ground shift, which grounded contact and pinning then override on
// the feet, from the human root orientation as captured (no smoothing).
TargetOptions Ungrounded() {
  TargetOptions o;
  o.ground_feet = false;
  o.pin_feet = false;
  o.root_smoothing_s = 0.0;
  return o;
}

// Robot FK at the map's calibration pose with the given root pose.
RobotData<double> CalibrationFk(const KeypointMap& map, const Eigen::Matrix3d& R_WR,
                                const Eigen::Vector3d& p_WR) {
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, p_WR, R_WR, map.calibration_q(), &data);
  return data;
}

Eigen::Vector3d KeypointPosition(const RobotData<double>& data, const Keypoint& kp) {
  return TransformPoint(data.X_WB[static_cast<size_t>(kp.body)], kp.p_BP);
}

// ---------------------------------------------------------------- derived offsets

// At the calibration pose with the human at rest, robot FK reproduces every orientation
// target. The human is turned by a global yaw (and the robot root with it), which catches an
// offset composed on the wrong side (R_JF · R_WJ instead of R_WJ · R_JF).
TEST(KeypointMapTest, CalibrationPoseMatchesTheRestPoseTargets) {
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  io::SmplxMotion motion = RestSmplxMotion(1);
  motion.poses.block<1, 3>(0, 0) << 0.3, 0.7, -0.2;  // a global orientation (SMPL-X frame)
  motion.trans.row(0) << 0.4, 1.1, -0.3;
  const HumanKeypoints human =
      ComputeHumanKeypoints(motion, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  const FootContacts contacts = DetectFootContacts(human);
  const RetargetTargets targets = ComputeRetargetTargets(
      map, ComputeHumanScaling(map, human.skeleton()), human, contacts, Ungrounded());

  const Eigen::Matrix3d R_WR = targets.root_rotation(0);
  // The root orientation is the human pelvis orientation (R_JR = I).
  EXPECT_TRUE(R_WR.isApprox(human.orientation(0, 0), 1e-12));
  const RobotData<double> data = CalibrationFk(map, R_WR, targets.position(0, map.root()));
  for (int k = 0; k < map.num_keypoints(); ++k) {
    const Keypoint& kp = map.keypoint(k);
    const Eigen::Matrix3d R_WF = FramePose(G1().model, data, kp.rotation_frame).R;
    EXPECT_LT((R_WF - targets.rotation(0, k)).norm(), 1e-12) << kp.name;
    // Rigid keypoints also land exactly where the calibrated robot has them.
    if (kp.offset == Keypoint::Offset::kRigid) {
      EXPECT_LT((KeypointPosition(data, kp) - targets.position(0, k)).norm(), 1e-12) << kp.name;
    }
  }
}

// Lowering the human's left arm by θ about the forward axis asks the robot for its
// calibration pose with the left shoulder roll reduced by θ: the G1's shoulder roll axis is
// the torso's forward axis (the shoulder pitch joint's 0.279 rad roll is undone by the roll
// joint's origin, up to 1e-4 rad in the URDF), so the arm's links turn by the same rotation.
TEST(KeypointMapTest, LoweredHumanArmMeansLessShoulderRoll) {
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  const double theta = 1.1;
  io::SmplxMotion motion = RestSmplxMotion(1);
  // SMPL-X left shoulder (joint 16) about the SMPL-X z axis (forward): -θ lowers the left arm.
  motion.poses.block<1, 3>(0, 3 * 16) << 0.0, 0.0, -theta;
  const HumanKeypoints human =
      ComputeHumanKeypoints(motion, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  const RetargetTargets targets = ComputeRetargetTargets(
      map, ComputeHumanScaling(map, human.skeleton()), human, DetectFootContacts(human));

  Eigen::VectorXd q = map.calibration_q();
  q(G1().model.JointIndex("left_shoulder_roll_joint")) -= theta;
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, Eigen::Vector3d::Zero().eval(), targets.root_rotation(0), q, &data);
  for (const std::string name : {"left_shoulder", "left_elbow", "left_wrist"}) {
    const int k = map.KeypointIndex(name);
    const Eigen::Matrix3d R_WF = FramePose(G1().model, data, map.keypoint(k).rotation_frame).R;
    const double angle = Eigen::AngleAxisd(R_WF.transpose() * targets.rotation(0, k)).angle();
    EXPECT_LT(angle, 1e-3) << name;
  }
  // And the unmoved right arm still matches the calibration exactly.
  const int right = map.KeypointIndex("right_elbow");
  const Eigen::Matrix3d R_right = FramePose(G1().model, data, map.keypoint(right).rotation_frame).R;
  EXPECT_LT((R_right - targets.rotation(0, right)).norm(), 1e-12);
}

// ---------------------------------------------------------------------------- scaling

// |a + b| of two URDF joint origins (a joint's origin, then its child joint's origin in the
// child link's frame; valid when the first joint's origin has no rotation), read by urdfdom.
double OriginChainLength(const urdf::ModelInterfaceSharedPtr& urdf,
                         const std::vector<std::string>& joints) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const std::string& j : joints) {
    const urdf::Vector3& p = urdf->getJoint(j)->parent_to_joint_origin_transform.position;
    sum += Eigen::Vector3d(p.x, p.y, p.z);
  }
  return sum.norm();
}

TEST(HumanScalingTest, ChainRatiosByHandOnAKnownSkeleton) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(G1().urdf_path.string());
  ASSERT_TRUE(urdf);
  // Robot segments at the calibration pose (legs at zero; the arm segments are rigid in their
  // links whatever the shoulder and elbow angles), from the URDF joint origins:
  //   hip_roll -> knee:       yaw origin + knee origin (the yaw joint's origin has no rotation)
  //   knee -> ankle_roll:     ankle pitch origin + ankle roll origin
  //   shoulder_roll -> elbow: shoulder yaw origin + elbow origin
  //   elbow -> wrist_yaw:     wrist roll + wrist pitch + wrist yaw origins
  const double robot_leg =
      OriginChainLength(urdf, {"left_hip_yaw_joint", "left_knee_joint"}) +
      OriginChainLength(urdf, {"left_ankle_pitch_joint", "left_ankle_roll_joint"});
  const double robot_arm =
      OriginChainLength(urdf, {"left_shoulder_yaw_joint", "left_elbow_joint"}) +
      OriginChainLength(
          urdf, {"left_wrist_roll_joint", "left_wrist_pitch_joint", "left_wrist_yaw_joint"});

  // A skeleton with round-number limbs (SMPL-X frame: y up, x the subject's left).
  SmplxSkeleton::RestJoints J = SmplxSkeleton::Neutral().rest_positions();
  J[1] = {0.1, -0.4, 0.0};   // left hip
  J[4] = {0.1, -0.8, 0.0};   // left knee:  0.4 below the hip
  J[7] = {0.1, -1.25, 0.0};  // left ankle: 0.45 below the knee -> leg 0.85
  J[2] = {-0.1, -0.4, 0.0};
  J[5] = {-0.1, -0.7, 0.0};
  J[8] = {-0.1, -1.0, 0.0};  // right leg 0.6
  J[16] = {0.2, 0.1, 0.0};
  J[18] = {0.5, 0.1, 0.0};
  J[20] = {0.5, 0.1, 0.4};  // left arm: 0.3 + 0.4 = 0.7 (the forearm points forward)
  J[17] = {-0.2, 0.1, 0.0};
  J[19] = {-0.5, 0.5, 0.0};
  J[21] = {-0.5, 0.5, 0.5};  // right arm: 0.5 + 0.5 = 1.0
  const SmplxSkeleton skeleton(J, "round-number test skeleton");

  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  const HumanScaling s = ComputeHumanScaling(map, skeleton);
  ASSERT_EQ(s.chains.size(), 4u);
  auto chain = [&](const std::string& name) -> const ChainScale& {
    for (const ChainScale& c : s.chains) {
      if (c.name == name) return c;
    }
    throw Error("no chain " + name);
  };
  EXPECT_NEAR(chain("left_leg").human_length, 0.85, 1e-12);
  EXPECT_NEAR(chain("left_leg").robot_length, robot_leg, 1e-9);
  EXPECT_NEAR(chain("left_leg").scale, robot_leg / 0.85, 1e-9);
  EXPECT_NEAR(chain("right_leg").scale, robot_leg / 0.6, 1e-9);  // the G1 is symmetric
  EXPECT_NEAR(chain("left_arm").scale, robot_arm / 0.7, 1e-9);
  EXPECT_NEAR(chain("right_arm").scale, robot_arm / 1.0, 1e-9);
  EXPECT_NEAR(s.root_scale, 0.5 * (robot_leg / 0.85 + robot_leg / 0.6), 1e-9);
  EXPECT_FALSE(s.root_from_config);

  // Overrides from the map win.
  ScratchDir dir("kpmap");
  std::string text = ReadTextFile(MapYaml());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"  left_leg: auto", "  left_leg: 0.5"}, {"root_scale: auto", "root_scale: 0.9"}}) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  }
  WriteTextFile(dir / "override.yaml", text);
  const KeypointMap custom = KeypointMap::Load(dir / "override.yaml", G1());
  const HumanScaling o = ComputeHumanScaling(custom, skeleton);
  EXPECT_DOUBLE_EQ(o.chains[0].scale, 0.5);
  EXPECT_TRUE(o.chains[0].from_config);
  EXPECT_DOUBLE_EQ(o.root_scale, 0.9);
  EXPECT_TRUE(o.root_from_config);
  EXPECT_NEAR(o.chains[1].scale, robot_leg / 0.6, 1e-9);
}

// ---------------------------------------------------------------------------- targets

// Random human poses: every scaled segment of the targets is the human bone scaled by its
// chain's factor, every rigid one has the robot's calibration length, and the soles sit on
// the floor on the contact frames.
TEST(RetargetTargetsTest, SegmentsAndGroundFollowTheConstruction) {
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  const int T = 40;
  io::SmplxMotion motion = RestSmplxMotion(T);
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < 22; ++j) {
      for (int a = 0; a < 3; ++a) motion.poses(t, 3 * j + a) = u(rng);
    }
    motion.trans.row(t) << u(rng), 1.2 + u(rng), u(rng);
  }
  const HumanKeypoints human =
      ComputeHumanKeypoints(motion, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  const HumanScaling scaling = ComputeHumanScaling(map, human.skeleton());
  FootContacts contacts = DetectFootContacts(human);
  // Declare every other frame planted for the left foot and none for the right, whatever the
  // motion, to pin down the vertical shift.
  contacts.contacts.setZero();
  for (int t = 0; t < T; t += 2) contacts.contacts(t, 0) = 1.0;
  const RetargetTargets targets =
      ComputeRetargetTargets(map, scaling, human, contacts, Ungrounded());

  for (int t = 0; t < T; ++t) {
    for (int k = 1; k < map.num_keypoints(); ++k) {
      const Keypoint& kp = map.keypoint(k);
      const double target_len = (targets.position(t, k) - targets.position(t, kp.parent)).norm();
      if (kp.offset == Keypoint::Offset::kScaled) {
        const int pj = map.keypoint(kp.parent).human_joint;
        const double bone = (human.position(t, kp.human_joint) - human.position(t, pj)).norm();
        EXPECT_NEAR(target_len, scaling.chains[static_cast<size_t>(kp.chain)].scale * bone, 1e-12);
      } else {
        EXPECT_NEAR(target_len, kp.robot_segment_length, 1e-12) << kp.name;
      }
    }
  }
  // Left ankle on its contact frames: the median of (z - sole height) is the floor, 0.
  const int ankle = map.KeypointIndex("left_ankle");
  std::vector<double> d;
  for (int t = 0; t < T; t += 2) {
    d.push_back(targets.position(t, ankle).z() - map.keypoint(ankle).sole_height);
  }
  std::sort(d.begin(), d.end());
  EXPECT_NEAR(0.5 * (d[d.size() / 2 - 1] + d[d.size() / 2]), 0.0, 1e-12);
  EXPECT_TRUE(targets.ground_from_contacts);
  EXPECT_EQ(targets.anchor_samples, T / 2);
  // The root target follows the scaled human pelvis horizontally.
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d p = scaling.root_scale * human.position(t, 0);
    EXPECT_NEAR(targets.position(t, 0).x(), p.x(), 1e-12);
    EXPECT_NEAR(targets.position(t, 0).y(), p.y(), 1e-12);
    EXPECT_NEAR(targets.position(t, 0).z(), p.z() - targets.ground_shift_z, 1e-12);
  }
}

// An asymmetric subject (the neutral skeleton's kind of asymmetry, exaggerated): its left hip
// sits 2 cm higher, its left leg is longer and splays 5 cm outwards at the knee, so both feet
// still stand on one floor at rest. Standing at rest, turned, bobbing and gesturing with the
// arms and spine (the legs keep their rest pose), the robot's two ankle targets must agree in
// height: the G1 stands on level hips with equal legs. The oracle is the robot's own
// calibration geometry: every scaled target segment points along the robot's calibration
// segment (turned by the pelvis yaw) and keeps the human bone's scaled length.
TEST(RetargetTargetsTest, AsymmetricSubjectStandsLevelOnTheRobot) {
  SmplxSkeleton::RestJoints J = SmplxSkeleton::Neutral().rest_positions();
  J[1] = {0.065, -0.430, -0.010};   // left hip, 2 cm above the right
  J[4] = {0.125, -0.820, -0.020};   // left knee, splayed outwards
  J[7] = {0.070, -1.230, -0.050};   // left ankle
  J[10] = {0.110, -1.290, 0.060};   // left foot
  J[2] = {-0.060, -0.450, -0.010};  // right hip
  J[5] = {-0.070, -0.840, -0.020};  // right knee: a straight leg
  J[8] = {-0.075, -1.230, -0.050};  // right ankle, level with the left
  J[11] = {-0.115, -1.290, 0.060};  // right foot
  const SmplxSkeleton skeleton(J, "asymmetric test skeleton");
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());

  const int T = 24;
  io::SmplxMotion motion = RestSmplxMotion(T);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int t = 0; t < T; ++t) {
    const double yaw = 0.1 * t;  // SMPL-X y is up: a turn on the spot
    motion.poses.block<1, 3>(t, 0) << 0.0, yaw, 0.0;
    motion.trans.row(t) << 0.01 * t, 0.02 * std::sin(t), -0.005 * t;  // bob and drift
    for (int j : {3, 6, 9, 13, 14, 16, 17, 18, 19, 20, 21}) {         // spine and arms only
      for (int a = 0; a < 3; ++a) motion.poses(t, 3 * j + a) = u(rng);
    }
  }
  const HumanKeypoints human = ComputeHumanKeypoints(motion, skeleton, HumanFkOptions::BodyOnly());
  const HumanScaling scaling = ComputeHumanScaling(map, skeleton);
  const FootContacts contacts = DetectFootContacts(human);
  // Ungrounded: grounded contact would put both planted ankles at the sole height anyway; this
  // is about the calibration, which also holds off the ground.
  const RetargetTargets targets =
      ComputeRetargetTargets(map, scaling, human, contacts, Ungrounded());

  const int left = map.KeypointIndex("left_ankle");
  const int right = map.KeypointIndex("right_ankle");
  // The robot's calibration ankles are at one height (the G1 is symmetric).
  ASSERT_NEAR(map.keypoint(left).p_WP_calib.z(), map.keypoint(right).p_WP_calib.z(), 1e-9);
  for (int t = 0; t < T; ++t) {
    EXPECT_NEAR(targets.position(t, left).z(), targets.position(t, right).z(), 0.002)
        << "frame " << t;
  }
  // Without the calibration (the human leg directions copied onto the robot's level hips) the
  // same stance puts the ankles centimetres apart: the test can fail.
  HumanScaling uncalibrated = scaling;
  for (Eigen::Matrix3d& R : uncalibrated.segment_calibration) R.setIdentity();
  const RetargetTargets raw =
      ComputeRetargetTargets(map, uncalibrated, human, contacts, Ungrounded());
  EXPECT_GT(std::abs(raw.position(0, left).z() - raw.position(0, right).z()), 0.005);
  std::cout << "asymmetric skeleton at rest: ankle target heights differ by "
            << raw.position(0, left).z() - raw.position(0, right).z() << " m uncalibrated, "
            << targets.position(0, left).z() - targets.position(0, right).z() << " m calibrated\n";

  // The neutral SMPL-X skeleton standing at rest: the same.
  const HumanKeypoints neutral = ComputeHumanKeypoints(RestSmplxMotion(1), SmplxSkeleton::Neutral(),
                                                       HumanFkOptions::BodyOnly());
  const HumanScaling neutral_scaling = ComputeHumanScaling(map, neutral.skeleton());
  const RetargetTargets at_rest = ComputeRetargetTargets(map, neutral_scaling, neutral,
                                                         DetectFootContacts(neutral), Ungrounded());
  EXPECT_NEAR(at_rest.position(0, left).z(), at_rest.position(0, right).z(), 0.002);
  HumanScaling neutral_raw = neutral_scaling;
  for (Eigen::Matrix3d& R : neutral_raw.segment_calibration) R.setIdentity();
  const RetargetTargets rest_raw =
      ComputeRetargetTargets(map, neutral_raw, neutral, DetectFootContacts(neutral), Ungrounded());
  std::cout << "neutral skeleton at rest: ankle target heights differ by "
            << rest_raw.position(0, left).z() - rest_raw.position(0, right).z()
            << " m uncalibrated, " << at_rest.position(0, left).z() - at_rest.position(0, right).z()
            << " m calibrated\n";

  // Every scaled segment: the robot's calibration direction, turned by the pelvis yaw.
  for (int t = 0; t < T; ++t) {
    const Eigen::Matrix3d R_yaw = human.orientation(t, 0);
    for (const std::string name : {"left_knee", "left_ankle", "right_knee", "right_ankle"}) {
      const int k = map.KeypointIndex(name);
      const Keypoint& kp = map.keypoint(k);
      const Keypoint& parent = map.keypoint(kp.parent);
      const Eigen::Vector3d seg = targets.position(t, k) - targets.position(t, kp.parent);
      const Eigen::Vector3d robot_dir = R_yaw * (kp.p_WP_calib - parent.p_WP_calib).normalized();
      EXPECT_LT((seg.normalized() - robot_dir).norm(), 1e-9) << name << " frame " << t;
      const double bone =
          (skeleton.rest_position(kp.human_joint) - skeleton.rest_position(parent.human_joint))
              .norm();
      EXPECT_NEAR(seg.norm(), scaling.chains[static_cast<size_t>(kp.chain)].scale * bone, 1e-9);
    }
  }
}

// ------------------------------------------------------------------------ foot contacts

// Body joints at fixed places, so the test controls the four contact joints directly.
HumanKeypoints StandingKeypoints(double fps, int frames) {
  HumanKeypoints h(fps, frames, SmplxSkeleton::Neutral(),
                   SelectHumanJoints(HumanFkOptions::BodyOnly()));
  for (int t = 0; t < frames; ++t) {
    for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
      h.mutable_position(t, j) = Eigen::Vector3d(0.0, 0.0, 1.0);
      h.mutable_orientation(t, j) = Eigen::Matrix3d::Identity();
    }
  }
  return h;
}

// Left foot planted (1 mm jitter); right foot stepping: a 1 s cycle of 0.5 s planted and
// 0.5 s swing, lifting 8 cm and moving forward. Times in seconds, so the same motion can be
// sampled at any rate.
void SetSteppingFeet(HumanKeypoints* h, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> jitter(-0.0005, 0.0005);
  const double ankle_z = 0.08, foot_z = 0.02;
  for (int t = 0; t < h->num_frames(); ++t) {
    const double s = t / h->fps();
    h->mutable_position(t, 7) = Eigen::Vector3d(jitter(*rng), 0.1, ankle_z + jitter(*rng));
    h->mutable_position(t, 10) = Eigen::Vector3d(0.12 + jitter(*rng), 0.12, foot_z + jitter(*rng));
    const double phase = s - std::floor(s);  // [0, 0.5) planted, [0.5, 1) swing
    const double cycle = std::floor(s);
    double x = 0.3 * cycle, lift = 0.0;
    if (phase >= 0.5) {
      const double u = (phase - 0.5) / 0.5;  // 0 -> 1 over the swing
      x += 0.3 * u;
      lift = 0.08 * std::sin(3.14159265358979 * u);
    }
    h->mutable_position(t, 8) = Eigen::Vector3d(x, -0.1, ankle_z + lift);
    h->mutable_position(t, 11) = Eigen::Vector3d(x + 0.12, -0.12, foot_z + lift);
  }
}

TEST(GroundContactTest, PlantedFootVersusSwingingFoot) {
  for (const double fps : {30.0, 60.0}) {
    std::mt19937_64 rng(5);
    HumanKeypoints h = StandingKeypoints(fps, static_cast<int>(4 * fps));
    SetSteppingFeet(&h, &rng);
    const FootContacts c = DetectFootContacts(h);
    ASSERT_EQ(c.contacts.rows(), h.num_frames());
    ASSERT_EQ(c.contacts.cols(), 2);
    EXPECT_TRUE(c.levels_from_contacts);
    EXPECT_NEAR(c.foot_level_z, 0.02, 0.002);
    EXPECT_NEAR(c.ankle_level_z, 0.08, 0.002);
    EXPECT_DOUBLE_EQ(c.ground_z, c.foot_level_z);
    for (int t = 0; t < h.num_frames(); ++t) {
      const double s = t / fps;
      const double phase = s - std::floor(s);
      EXPECT_EQ(c.contacts(t, 0), 1.0) << "left, frame " << t << " at " << fps << " fps";
      // Swinging at 0.6 m/s forward: never a contact (the last planted frame, whose step to
      // the next frame already is the swing's first, is excluded with a margin).
      if (phase > 0.5 + 0.5 / fps && phase < 1.0 - 1.5 / fps) {
        EXPECT_EQ(c.contacts(t, 1), 0.0) << "right swing, frame " << t << " at " << fps;
      }
      if (phase > 1.5 / fps && phase < 0.5 - 1.5 / fps) {
        EXPECT_EQ(c.contacts(t, 1), 1.0) << "right planted, frame " << t << " at " << fps;
      }
    }
  }
}

TEST(GroundContactTest, AFootHeldStillInTheAirIsNotAContact) {
  std::mt19937_64 rng(9);
  HumanKeypoints h = StandingKeypoints(30.0, 120);
  SetSteppingFeet(&h, &rng);
  // Right foot raised 15 cm and held still for 50 frames: still, but off the floor.
  for (int t = 60; t < 110; ++t) {
    h.mutable_position(t, 8) = Eigen::Vector3d(0.6, -0.1, 0.23);
    h.mutable_position(t, 11) = Eigen::Vector3d(0.72, -0.12, 0.17);
  }
  const FootContacts c = DetectFootContacts(h);
  EXPECT_NEAR(c.foot_level_z, 0.02, 0.002);  // the held foot does not lift the floor
  for (int t = 61; t < 109; ++t) EXPECT_EQ(c.contacts(t, 1), 0.0) << t;
  for (int t = 0; t < 120; ++t) EXPECT_EQ(c.contacts(t, 0), 1.0) << t;
}

TEST(GroundContactTest, NoStillFrameFallsBackToAPercentile) {
  HumanKeypoints h = StandingKeypoints(30.0, 50);
  for (int t = 0; t < 50; ++t) {  // both feet sliding at 1.5 m/s, never still
    for (int j : kContactJoints) h.mutable_position(t, j) = Eigen::Vector3d(0.05 * t, 0.0, 0.1);
  }
  const FootContacts c = DetectFootContacts(h);
  EXPECT_FALSE(c.levels_from_contacts);
  EXPECT_NEAR(c.ground_z, 0.1, 1e-12);
  EXPECT_EQ(c.contacts.sum(), 0.0);
}

}  // namespace
}  // namespace ikeer::retarget
