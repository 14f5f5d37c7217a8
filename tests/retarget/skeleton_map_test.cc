// Tests of retarget/skeleton_map: the shipped maps load and cover what the keypoint map
// needs; the CMU map resolves against the real clips' joints (../shared, when present) and
// the LAFAN1 map against LAFAN1's published joint names; gaps and bad files are clear errors.
#include "retarget/skeleton_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/bvh.h"
#include "io/error.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {
namespace {

using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::SharedDir;
using ::ikeer::testing::SourceDir;
using ::ikeer::testing::WriteTextFile;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::filesystem::path MapPath(const std::string& name) {
  return SourceDir() / "configs" / "skeleton_maps" / name;
}

// The SMPL-X joints configs/keypoint_maps/g1_smplx.yaml uses, plus the feet (contacts).
std::vector<int> KeypointJoints() {
  std::vector<int> out;
  for (const char* n :
       {"pelvis", "spine3", "left_hip", "left_knee", "left_ankle", "right_hip", "right_knee",
        "right_ankle", "left_shoulder", "left_elbow", "left_wrist", "right_shoulder", "right_elbow",
        "right_wrist", "left_foot", "right_foot"}) {
    out.push_back(SmplxJointIndex(n));
  }
  return out;
}

// LAFAN1's 22 joints as published with the dataset.
const std::vector<std::string> kLafan1 = {
    "Hips",          "LeftUpLeg", "LeftLeg",      "LeftFoot", "LeftToe",     "RightUpLeg",
    "RightLeg",      "RightFoot", "RightToe",     "Spine",    "Spine1",      "Spine2",
    "Neck",          "Head",      "LeftShoulder", "LeftArm",  "LeftForeArm", "LeftHand",
    "RightShoulder", "RightArm",  "RightForeArm", "RightHand"};

TEST(SkeletonMapTest, ShippedMapsLoadAndResolve) {
  const SkeletonMap lafan = SkeletonMap::Load(MapPath("lafan1.yaml"));
  EXPECT_EQ(lafan.skeleton(), "lafan1");
  EXPECT_EQ(lafan.joints().size(), 22u);
  const std::vector<int> idx = lafan.Resolve(kLafan1, KeypointJoints(), "lafan1 names");
  ASSERT_EQ(idx.size(), KeypointJoints().size());
  EXPECT_EQ(kLafan1[idx[0]], "Hips");
  EXPECT_EQ(kLafan1[idx[14]], "LeftToe");
  EXPECT_EQ(*lafan.SourceFor(SmplxJointIndex("spine3")), "Spine2");

  const SkeletonMap cmu = SkeletonMap::Load(MapPath("cmu.yaml"));
  EXPECT_EQ(cmu.skeleton(), "cmu");
  EXPECT_EQ(*cmu.SourceFor(smplx_joint::kLeftWrist), "LeftHand");
  EXPECT_EQ(cmu.SourceFor(smplx_joint::kJaw), nullptr);
  const std::filesystem::path clip = SharedDir() / "data" / "cmu_mocap" / "01_01.bvh";
  if (SharedDir().empty() || !std::filesystem::exists(clip)) {
    GTEST_SKIP() << "../shared/data/cmu_mocap not present";
  }
  const io::BvhFile bvh = io::ReadBvhFile(clip.string());
  std::vector<std::string> names;
  for (const io::BvhJoint& j : bvh.joints) names.push_back(j.name);
  std::vector<int> all;
  for (const auto& [j, name] : cmu.joints()) all.push_back(j);
  const std::vector<int> r = cmu.Resolve(names, all, clip.string());
  for (size_t k = 0; k < all.size(); ++k) EXPECT_EQ(names[r[k]], *cmu.SourceFor(all[k]));
}

TEST(SkeletonMapTest, GapsAreListedAllAtOnce) {
  const SkeletonMap lafan = SkeletonMap::Load(MapPath("lafan1.yaml"));
  std::vector<std::string> names = kLafan1;
  names.erase(names.begin() + 4);   // LeftToe
  names.erase(names.begin() + 16);  // LeftHand (shifted by one)
  std::vector<int> needed = KeypointJoints();
  needed.push_back(smplx_joint::kJaw);
  EXPECT_THAT(
      [&] { lafan.Resolve(names, needed, "clip.bvh"); },
      ThrowsMessage<Error>(AllOf(
          HasSubstr("clip.bvh: skeleton map"), HasSubstr("lafan1.yaml (lafan1)"),
          HasSubstr("joints missing from the file: 'LeftHand' (for left_wrist), 'LeftToe' (for "
                    "left_foot)"),
          HasSubstr("SMPL-X joints the map has no entry for: jaw"),
          HasSubstr("the file's joints are: Hips, LeftUpLeg"))));
}

TEST(SkeletonMapTest, BadFilesNameTheKey) {
  ScratchDir dir("skeleton-map");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"skeleton: x\njoints:\n  pelvis: Hips\n  elbow: LeftForeArm\n",
       "joints.elbow: not an SMPL-X joint name"},
      {"skeleton: x\njoints:\n  pelvis: Hips\n  left_hip: Hips\n",
       "joints.left_hip: 'Hips' already stands for pelvis"},
      {"skeleton: x\njoints: {}\n", "joints: must be a non-empty mapping"},
      {"joints:\n  pelvis: Hips\n", "skeleton: missing"},
      {"skeleton: x\njoints:\n  pelvis: Hips\nextra: 1\n", "extra: unknown key"},
      {"skeleton: x\njoints:\n  pelvis: [a, b]\n", "joints.pelvis"},
      // Found by the skeleton_map fuzz target (tests/fuzz/regressions/skeleton_map/).
      {"skeleton: x\njoints:\n  ? [a, b]\n  : Hips\n", "joints: keys must be plain names"},
      {"skeleton: x\njoints:\n  pelvis: A\n  pelvis: B\n", "joints.pelvis: given twice"},
  };
  int i = 0;
  for (const auto& [text, reason] : cases) {
    const auto path = dir / ("m" + std::to_string(i++) + ".yaml");
    WriteTextFile(path, text);
    try {
      SkeletonMap::Load(path);
      ADD_FAILURE() << "accepted: " << reason;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string())) << reason;
      EXPECT_THAT(e.what(), HasSubstr(reason));
    }
  }
  // Names with colons and spaces are kept as written (quoted in YAML).
  const auto path = dir / "mixamo.yaml";
  WriteTextFile(path,
                "skeleton: mixamo\njoints:\n  pelvis: \"mixamorig:Hips\"\n  head: 'Head Top'\n");
  const SkeletonMap m = SkeletonMap::Load(path);
  EXPECT_EQ(*m.SourceFor(smplx_joint::kPelvis), "mixamorig:Hips");
  EXPECT_EQ(*m.SourceFor(smplx_joint::kHead), "Head Top");
}

}  // namespace
}  // namespace ikeer::retarget
