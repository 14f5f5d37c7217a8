// The keypoint map's loading: the shipped G1 map, its anchors and metric point sets, and the
// error messages for a broken map (each naming the file, the key and the bad value). What the
// map drives -- orientation offsets, scaling, the per-frame targets, foot contacts -- is in
// retarget_targets_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::G1;
using ikeer::testing::ReadTextFile;
using ikeer::testing::ScratchDir;
using ikeer::testing::SourceDir;
using ikeer::testing::WriteTextFile;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::filesystem::path MapYaml() { return SourceDir() / "configs/keypoint_maps/g1_smplx.yaml"; }

// The shipped map with `from` replaced by `to` (which must occur), written to `dir`.
std::filesystem::path EditedMap(const ScratchDir& dir, const std::string& from,
                                const std::string& to) {
  std::string text = ReadTextFile(MapYaml());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the shipped map";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const std::filesystem::path path = dir / "edited_map.yaml";
  WriteTextFile(path, text);
  return path;
}

std::string LoadError(const std::filesystem::path& path) {
  try {
    KeypointMap::Load(path, G1());
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// ------------------------------------------------------------------------------ loading

TEST(KeypointMapTest, LoadsTheShippedG1Map) {
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  EXPECT_EQ(map.robot_name(), "unitree_g1_29dof");
  EXPECT_THAT(map.stages(), ::testing::ElementsAre("ik_init", "refine"));
  ASSERT_EQ(map.num_keypoints(), 14);
  EXPECT_EQ(map.keypoint(map.root()).name, "pelvis");
  EXPECT_EQ(map.keypoint(map.root()).body, 0);
  // Parents precede children; non-roots have a parent.
  for (int k = 1; k < map.num_keypoints(); ++k) {
    EXPECT_GE(map.keypoint(k).parent, 0);
    EXPECT_LT(map.keypoint(k).parent, k);
  }
  // The orientation link defaults to the position link and can be overridden.
  const Keypoint& knee = map.keypoint(map.KeypointIndex("left_knee"));
  EXPECT_EQ(knee.robot_rotation, "left_knee_link");
  EXPECT_EQ(knee.human_joint, 4);
  const Keypoint& hip = map.keypoint(map.KeypointIndex("left_hip"));
  EXPECT_EQ(hip.robot_rotation, "left_hip_yaw_link");
  EXPECT_EQ(hip.offset, Keypoint::Offset::kRigid);
  // The calibration pose is read by joint name into q order.
  EXPECT_DOUBLE_EQ(map.calibration_q()(G1().model.JointIndex("left_shoulder_roll_joint")), 1.37);
  EXPECT_DOUBLE_EQ(map.calibration_q()(G1().model.JointIndex("left_knee_joint")), 0.0);
  const std::vector<KeypointWeights> w = map.Weights("ik_init");
  ASSERT_EQ(w.size(), 14u);
  EXPECT_GT(w[static_cast<size_t>(map.KeypointIndex("left_ankle"))].position, 0.0);
}

TEST(KeypointMapTest, AnchorsAreTheAnklesWithTheSoleHeightOfRobotYaml) {
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  // Oracle: robot.yaml's contact points (declared in the ankle roll link frame) and the fact
  // that the G1's ankle roll link is level at zero leg angles; the ankle keypoint is the link
  // origin, so its height above the sole is minus the lowest contact point's z.
  for (const std::string side : {"left", "right"}) {
    const FootDescription& foot = G1().foot(side);
    double lowest = 0.0;
    for (int p : foot.contact_points) {
      for (const NamedPoint& np : G1().points) {
        if (np.name == G1().model.point(p).name) lowest = std::min(lowest, np.p_LP.z());
      }
    }
    const Keypoint& ankle = map.keypoint(map.KeypointIndex(side + "_ankle"));
    EXPECT_EQ(ankle.contact_side, side == "left" ? 0 : 1);
    EXPECT_NEAR(ankle.sole_height, -lowest, 1e-12) << side;
  }
  int anchors = 0;
  for (const Keypoint& kp : map.keypoints()) anchors += kp.contact_side >= 0 ? 1 : 0;
  EXPECT_EQ(anchors, 2);
}

TEST(KeypointMapTest, ErrorsNameTheFileAndTheMissingLink) {
  ScratchDir dir("kpmap");
  const auto path = EditedMap(dir, "robot: left_knee_link", "robot: left_knee_lnk");
  EXPECT_THAT(LoadError(path), AllOf(HasSubstr(path.string()), HasSubstr("left_knee_lnk"),
                                     HasSubstr("keypoints.left_knee.robot")));
}

TEST(KeypointMapTest, ErrorsNameTheMissingRotationLink) {
  ScratchDir dir("kpmap");
  const auto path =
      EditedMap(dir, "robot_rotation: left_hip_yaw_link", "robot_rotation: left_hip_yaw_lnk");
  EXPECT_THAT(LoadError(path), AllOf(HasSubstr(path.string()), HasSubstr("left_hip_yaw_lnk")));
}

TEST(KeypointMapTest, ErrorsNameTheUnknownHumanJoint) {
  ScratchDir dir("kpmap");
  const auto path = EditedMap(dir, "human: left_elbow", "human: left_elbo");
  EXPECT_THAT(LoadError(path),
              AllOf(HasSubstr(path.string()), HasSubstr("'left_elbo'"), HasSubstr("SMPL-X joint")));
}

TEST(KeypointMapTest, ErrorsNameTheUnknownCalibrationJoint) {
  ScratchDir dir("kpmap");
  const auto path = EditedMap(dir, "left_elbow_joint: 1.5708", "left_elbow_jiont: 1.5708");
  EXPECT_THAT(LoadError(path), AllOf(HasSubstr(path.string()), HasSubstr("left_elbow_jiont"),
                                     HasSubstr("calibration_pose")));
}

TEST(KeypointMapTest, ErrorsForMissingStageWeightsUnknownKeysAndOrder) {
  ScratchDir dir("kpmap");
  // A keypoint without refine weights.
  EXPECT_THAT(LoadError(EditedMap(dir,
                                  "      ik_init: {position: 1000, rotation: 10}\n"
                                  "      refine: {position: 100, rotation: 5}\n",
                                  "      ik_init: {position: 1000, rotation: 10}\n")),
              AllOf(HasSubstr("keypoints.pelvis.weights.refine"), HasSubstr("missing")));
  // A typo'd key is an error, not silently ignored.
  EXPECT_THAT(LoadError(EditedMap(dir, "    chain: left_arm", "    chian: left_arm")),
              HasSubstr("chian"));
  // A parent declared later.
  EXPECT_THAT(LoadError(EditedMap(dir, "parent: left_hip", "parent: left_ankle")),
              AllOf(HasSubstr("keypoints.left_knee.parent"), HasSubstr("left_ankle")));
  // An undeclared chain.
  EXPECT_THAT(LoadError(EditedMap(dir, "chain: right_arm", "chain: right_ram")),
              HasSubstr("right_ram"));
  // A map for another robot.
  EXPECT_THAT(LoadError(EditedMap(dir, "robot: unitree_g1_29dof", "robot: unitree_h1")),
              AllOf(HasSubstr("unitree_h1"), HasSubstr("unitree_g1_29dof")));
  // Negative weights.
  EXPECT_THAT(LoadError(EditedMap(dir, "refine: {position: 100, rotation: 5}",
                                  "refine: {position: -1, rotation: 5}")),
              HasSubstr(">= 0"));
  // Missing file.
  EXPECT_THAT(LoadError(dir / "nope.yaml"), HasSubstr("cannot open"));
  // Asking for a stage the map does not have names it.
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  try {
    map.Weights("ik_nit");
    ADD_FAILURE() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("ik_nit"), HasSubstr(MapYaml().string())));
  }
}

// The metrics' point sets come from the map: the G1's are the sets the metrics were defined
// over before they were configuration (PHUMA's 12 keypoints; Align's 7 links, written out here
// from metrics.md), and every broken entry names its key.
TEST(KeypointMapTest, MetricPointSetsFromTheMap) {
  const KeypointMap map = KeypointMap::Load(MapYaml(), G1());
  const MetricPointSets& sets = map.metrics();
  std::vector<std::string> g_mpjpe;
  for (int k : sets.g_mpjpe) g_mpjpe.push_back(map.keypoint(k).name);
  EXPECT_EQ(g_mpjpe, (std::vector<std::string>{"left_hip", "right_hip", "left_knee", "right_knee",
                                               "left_ankle", "right_ankle", "left_shoulder",
                                               "right_shoulder", "left_elbow", "right_elbow",
                                               "left_wrist", "right_wrist"}));
  const std::vector<std::pair<std::string, int>> align = {
      {"torso_link", 9},           {"left_shoulder_yaw_link", 16}, {"right_shoulder_yaw_link", 17},
      {"left_elbow_link", 18},     {"right_elbow_link", 19},       {"left_wrist_yaw_link", 20},
      {"right_wrist_yaw_link", 21}};
  ASSERT_EQ(sets.align.size(), align.size());
  for (size_t i = 0; i < align.size(); ++i) {
    EXPECT_EQ(sets.align[i].link, align[i].first);
    EXPECT_EQ(sets.align[i].human_joint, align[i].second);
    const RobotModel::Frame& f = G1().model.frame(G1().model.FrameIndex(align[i].first));
    EXPECT_EQ(sets.align[i].body, f.body);
    EXPECT_EQ(sets.align[i].chain, i == 0 ? "" : (i % 2 == 1 ? "left_arm" : "right_arm"));
  }
  EXPECT_EQ(sets.energy.size(), 7u);
  EXPECT_EQ(map.keypoint(sets.jerk[0]).robot, "left_wrist_yaw_link");

  ScratchDir dir("kpmap_metrics");
  EXPECT_THAT(LoadError(EditedMap(dir, "\nmetrics:\n", "\nmetricz:\n")), HasSubstr("metricz"));
  EXPECT_THAT(LoadError(EditedMap(dir, "jerk: [left_wrist,", "jerk: [left_hand,")),
              AllOf(HasSubstr("metrics.jerk[0]"), HasSubstr("'left_hand'")));
  EXPECT_THAT(LoadError(EditedMap(dir, "jerk: [left_wrist, right_wrist,",
                                  "jerk: [left_wrist, left_wrist,")),
              AllOf(HasSubstr("metrics.jerk[1]"), HasSubstr("twice")));
  EXPECT_THAT(
      LoadError(EditedMap(dir, "link: torso_link, scale: root", "link: torso, scale: root")),
      AllOf(HasSubstr("metrics.align[0].link"), HasSubstr("'torso'")));
  EXPECT_THAT(
      LoadError(EditedMap(dir, "link: torso_link, scale: root", "link: torso_link, scale: spine")),
      AllOf(HasSubstr("metrics.align[0].scale"), HasSubstr("'spine'")));
  EXPECT_THAT(LoadError(EditedMap(dir, "  energy: [torso,", "  energy: []\n  nrg: [torso,")),
              AllOf(HasSubstr("edited_map.yaml"), HasSubstr("metrics")));
}

}  // namespace
}  // namespace ikeer::retarget
