// The compiled-in SMPL-X tree and neutral rest skeleton. Oracle: the reference CSV itself
// (parsed here independently; figures must match bit for bit), and the tree as beat2.md
// describes it.
#include "retarget/smplx_skeleton.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::retarget {
namespace {

using ::testing::HasSubstr;

struct CsvRow {
  int index;
  std::string name;
  int parent;
  double x, y, z;
};

std::vector<CsvRow> ReadSkeletonCsv(const std::string& text) {
  std::vector<CsvRow> rows;
  std::istringstream in(text);
  std::string line;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {  // index,name,parent,x,y,z
      header_seen = true;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    EXPECT_EQ(cells.size(), 6u) << line;
    if (cells.size() != 6) continue;
    rows.push_back({std::atoi(cells[0].c_str()), cells[1], std::atoi(cells[2].c_str()),
                    std::strtod(cells[3].c_str(), nullptr), std::strtod(cells[4].c_str(), nullptr),
                    std::strtod(cells[5].c_str(), nullptr)});
  }
  return rows;
}

TEST(SmplxSkeletonTest, NeutralSkeletonIsTheReferenceCsvExactly) {
  if (testing::SharedDir().empty()) GTEST_SKIP() << "../shared not present";
  const std::vector<CsvRow> rows = ReadSkeletonCsv(
      testing::ReadTextFile(testing::SharedDir() / "reference" / "smplx_skeleton.csv"));
  ASSERT_EQ(rows.size(), 55u);
  const SmplxSkeleton& sk = SmplxSkeleton::Neutral();
  for (const CsvRow& r : rows) {
    const int j = r.index;
    ASSERT_GE(j, 0);
    ASSERT_LT(j, 55);
    EXPECT_EQ(SmplxJointName(j), r.name);
    EXPECT_EQ(SmplxParent(j), r.parent) << r.name;
    EXPECT_EQ(SmplxJointIndex(r.name), j);
    // Same decimal text -> the same double: no rounding anywhere on the way.
    EXPECT_EQ(sk.rest_position(j).x(), r.x) << r.name;
    EXPECT_EQ(sk.rest_position(j).y(), r.y) << r.name;
    EXPECT_EQ(sk.rest_position(j).z(), r.z) << r.name;
  }
}

TEST(SmplxSkeletonTest, TreeIsTheDocumentedSmplxTree) {
  // beat2.md: joint order and the slices of `poses`.
  EXPECT_EQ(kSmplxNumJoints, 55);
  EXPECT_EQ(kSmplxPoseSize, 165);
  EXPECT_EQ(SmplxParent(0), -1);
  EXPECT_EQ(SmplxJointName(smplx_joint::kLeftElbow), "left_elbow");
  EXPECT_EQ(SmplxJointName(smplx_joint::kRightWrist), "right_wrist");
  EXPECT_EQ(SmplxJointName(smplx_joint::kJaw), "jaw");
  EXPECT_EQ(SmplxJointName(smplx_joint::kLeftHandFirst), "left_index1");
  EXPECT_EQ(SmplxJointName(smplx_joint::kRightHandFirst), "right_index1");
  EXPECT_EQ(SmplxJointName(39), "left_thumb3");
  EXPECT_EQ(SmplxJointName(54), "right_thumb3");
  // Arm chains: collar 13 <- spine3 9; shoulder 16 <- 13; elbow 18 <- 16; wrist 20 <- 18.
  EXPECT_EQ(SmplxParent(13), 9);
  EXPECT_EQ(SmplxParent(16), 13);
  EXPECT_EQ(SmplxParent(18), 16);
  EXPECT_EQ(SmplxParent(20), 18);
  // The five finger roots of each hand hang off its wrist.
  for (int j : {25, 28, 31, 34, 37}) EXPECT_EQ(SmplxParent(j), 20) << j;
  for (int j : {40, 43, 46, 49, 52}) EXPECT_EQ(SmplxParent(j), 21) << j;
  for (int j : {22, 23, 24}) EXPECT_EQ(SmplxParent(j), 15) << j;
  // Topological order, which FK's single ascending loop relies on.
  for (int j = 1; j < 55; ++j) {
    EXPECT_GE(SmplxParent(j), 0);
    EXPECT_LT(SmplxParent(j), j);
  }
  // The hand/face classification matches the `poses` slices [66:75] face, [75:165] hands.
  for (int j = 0; j < 55; ++j) {
    EXPECT_EQ(IsSmplxFaceJoint(j), 3 * j >= 66 && 3 * j < 75) << j;
    EXPECT_EQ(IsSmplxHandJoint(j), 3 * j >= 75) << j;
  }
}

TEST(SmplxSkeletonTest, LookupErrorsNameTheCulprit) {
  try {
    SmplxJointIndex("left_toe");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("left_toe"));
  }
  EXPECT_THROW(SmplxJointName(55), Error);
  EXPECT_THROW(SmplxParent(-1), Error);
  EXPECT_THROW(SmplxSkeleton::Neutral().rest_position(55), Error);
}

TEST(SmplxSkeletonTest, BoneLengthsAndOffsetsFromRestPositions) {
  const SmplxSkeleton& sk = SmplxSkeleton::Neutral();
  // Left forearm from the CSV rows 18 and 20, by hand.
  const double dx = 0.6701906323432922 - 0.4182038903236389;
  const double dy = 0.03631401062011719 - 0.01309278141707182;
  const double dz = -0.06068652495741844 - -0.058214444667100906;
  EXPECT_DOUBLE_EQ(sk.bone_length(smplx_joint::kLeftWrist), std::sqrt(dx * dx + dy * dy + dz * dz));
  EXPECT_NEAR(sk.bone_length(smplx_joint::kLeftWrist), 0.253, 0.001);
  EXPECT_EQ(sk.bone_length(0), 0.0);
  EXPECT_EQ(sk.rest_offset(0), sk.rest_position(0));
  // A mean-shape body is nearly symmetric: left and right bones agree within 2.5 cm.
  const std::pair<int, int> pairs[] = {{1, 2}, {4, 5}, {7, 8}, {16, 17}, {18, 19}, {20, 21}};
  for (auto [l, r] : pairs) {
    EXPECT_NEAR(sk.bone_length(l), sk.bone_length(r), 0.025) << SmplxJointName(l);
  }
  // Offsets telescope back to the positions along every chain.
  for (int j = 0; j < 55; ++j) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int a = j; a >= 0; a = SmplxParent(a)) sum += sk.rest_offset(a);
    EXPECT_LT((sum - sk.rest_position(j)).norm(), 1e-15) << j;
  }
}

TEST(SmplxSkeletonTest, CustomRestJointsAndNonFiniteRejection) {
  SmplxSkeleton::RestJoints J;
  for (int j = 0; j < 55; ++j) J[j] = Eigen::Vector3d(0.01 * j, -0.02 * j, 0.5);
  const SmplxSkeleton sk(J, "test joints");
  EXPECT_EQ(sk.source(), "test joints");
  EXPECT_EQ(sk.rest_position(30), J[30]);
  EXPECT_LT((sk.rest_offset(30) - (J[30] - J[29])).norm(), 1e-17);
  EXPECT_NEAR(sk.bone_length(30), std::sqrt(0.01 * 0.01 + 0.02 * 0.02), 1e-15);
  J[18].y() = std::nan("");
  try {
    SmplxSkeleton bad(J, "bad joints");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad joints"));
    EXPECT_THAT(e.what(), HasSubstr("left_elbow"));
  }
}

}  // namespace
}  // namespace ikeer::retarget
