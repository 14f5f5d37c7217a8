// MapJointMotion: a source skeleton's joint frames as SMPL-X keypoints. Oracles: SMPL-X FK
// itself (its joint frames, written as a "source" skeleton with SMPL-X's names and rest pose,
// must map back exactly), and geometry (a source whose rest arm and leg point elsewhere, posed so
// its limbs lie where SMPL-X's rest limbs do, must give SMPL-X's rest orientations: identity).
#include "retarget/joint_motion_keypoints.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <tuple>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/frame_conversion.h"

namespace ikeer::retarget {
namespace {

namespace sj = smplx_joint;
using ::testing::HasSubstr;

// A skeleton map naming, for each SMPL-X body joint, the joint of the same name.
SkeletonMap IdentityMap(const testing::ScratchDir& dir) {
  std::string yaml = "skeleton: smplx_names\njoints:\n";
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    const std::string name(SmplxJointName(j));
    yaml += "  " + name + ": " + name + "\n";
  }
  testing::WriteTextFile(dir / "identity.yaml", yaml);
  return SkeletonMap::Load(dir / "identity.yaml");
}

// The body joints of `kp` as a JointMotion with SMPL-X names; rest pose = `skeleton`'s.
io::JointMotion AsJointMotion(const HumanKeypoints& kp, const SmplxSkeleton& skeleton) {
  io::JointMotion m;
  m.fps = kp.fps();
  m.num_frames = kp.num_frames();
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    m.names.emplace_back(SmplxJointName(j));
    m.parents.push_back(SmplxParent(j));
    m.rest_p_WJ.push_back(SmplxToRobotPosition(skeleton.rest_position(j)));
  }
  for (int t = 0; t < kp.num_frames(); ++t) {
    for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
      m.p_WJ.push_back(kp.position(t, j));
      m.R_WJ.push_back(kp.orientation(t, j));
    }
  }
  return m;
}

TEST(JointMotionKeypointsTest, SmplxOwnJointFramesMapBackExactly) {
  testing::ScratchDir dir("jm_identity");
  const SmplxSkeleton& neutral = SmplxSkeleton::Neutral();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.4);
  io::SmplxMotion motion;
  motion.fps = 30;
  motion.poses = Eigen::MatrixXd::Zero(6, kSmplxPoseSize);
  motion.trans = Eigen::MatrixXd::Zero(6, 3);
  for (int t = 0; t < 6; ++t) {
    for (int c = 0; c < 3 * kSmplxNumBodyJoints; ++c) motion.poses(t, c) = n(rng);
    for (int c = 0; c < 3; ++c) motion.trans(t, c) = n(rng);
  }
  const HumanKeypoints fk = ComputeHumanKeypoints(motion, neutral, HumanFkOptions::BodyOnly());
  const HumanKeypoints mapped =
      MapJointMotion(AsJointMotion(fk, neutral), IdentityMap(dir), "smplx_as_source");
  ASSERT_EQ(mapped.num_frames(), 6);
  for (int t = 0; t < 6; ++t) {
    for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
      EXPECT_LT((mapped.position(t, j) - fk.position(t, j)).norm(), 1e-12) << t << " " << j;
      EXPECT_LT((mapped.orientation(t, j) - fk.orientation(t, j)).norm(), 1e-12) << t << " " << j;
    }
  }
  // The rest skeleton is the source's: the same bone lengths as the neutral skeleton.
  for (int j = 1; j < kSmplxNumBodyJoints; ++j) {
    EXPECT_NEAR(mapped.skeleton().bone_length(j), neutral.bone_length(j), 1e-12) << j;
  }
}

TEST(JointMotionKeypointsTest, AnotherRestPoseIsMeasuredFromSmplxsRest) {
  testing::ScratchDir dir("jm_rest");
  const SmplxSkeleton& neutral = SmplxSkeleton::Neutral();
  // The source's rest pose: SMPL-X's, except the left arm (shoulder, elbow, wrist) turned up by
  // A about the shoulder and the right leg (knee, ankle, foot) splayed by B about the hip, both
  // about axes perpendicular to the bone so A and B are the shortest rotations between the rest
  // bones.
  std::vector<Eigen::Vector3d> rest(kSmplxNumBodyJoints);
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    rest[j] = SmplxToRobotPosition(neutral.rest_position(j));
  }
  const Eigen::Vector3d arm = rest[sj::kLeftElbow] - rest[sj::kLeftShoulder];
  const Eigen::Vector3d leg = rest[sj::kRightKnee] - rest[sj::kRightHip];
  const Eigen::Matrix3d A =
      Eigen::AngleAxisd(0.3, arm.cross(Eigen::Vector3d::UnitZ()).normalized()).toRotationMatrix();
  const Eigen::Matrix3d B =
      Eigen::AngleAxisd(0.35, leg.cross(Eigen::Vector3d::UnitX()).normalized()).toRotationMatrix();
  io::JointMotion m;
  m.fps = 30;
  m.num_frames = 1;
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    m.names.emplace_back(SmplxJointName(j));
    m.parents.push_back(SmplxParent(j));
    Eigen::Vector3d p = rest[j];
    if (j == sj::kLeftElbow || j == sj::kLeftWrist) {
      p = rest[sj::kLeftShoulder] + A * (rest[j] - rest[sj::kLeftShoulder]);
    }
    if (j == sj::kRightKnee || j == sj::kRightAnkle || j == sj::kRightFoot) {
      p = rest[sj::kRightHip] + B * (rest[j] - rest[sj::kRightHip]);
    }
    m.rest_p_WJ.push_back(p);
  }
  // Frame 0: the source turns those limbs back (A^T, B^T), so they lie where SMPL-X's rest ones
  // do; every other joint stays at rest.
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    m.p_WJ.push_back(rest[j]);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (j == sj::kLeftShoulder || j == sj::kLeftElbow || j == sj::kLeftWrist) R = A.transpose();
    if (j == sj::kRightHip || j == sj::kRightKnee || j == sj::kRightAnkle || j == sj::kRightFoot) {
      R = B.transpose();
    }
    m.R_WJ.push_back(R);
  }
  const HumanKeypoints kp = MapJointMotion(m, IdentityMap(dir), "turned_rest");
  // The turned limbs read as SMPL-X's rest pose: exactly where A and B were the shortest
  // rotation between the rest bones (the upper arm, the thigh)...
  for (int j : {sj::kLeftShoulder, sj::kRightHip}) {
    EXPECT_LT((kp.orientation(0, j) - Eigen::Matrix3d::Identity()).norm(), 1e-9)
        << SmplxJointName(j);
  }
  // ...and up to a small twist about the bone further down (A and B turned the forearm and the
  // shank about an axis not quite perpendicular to them): the bone lies on SMPL-X's rest bone.
  // The twist left is at most the turn's component along the bone, angle · |axis · bone|.
  const Eigen::AngleAxisd a(A), b(B);
  for (auto [j, child, turn] : {std::tuple{sj::kLeftElbow, sj::kLeftWrist, a},
                                std::tuple{sj::kRightKnee, sj::kRightAnkle, b}}) {
    const Eigen::Vector3d d = (rest[child] - rest[j]).normalized();
    EXPECT_LT((kp.orientation(0, j) * d - d).norm(), 1e-9) << SmplxJointName(j);
    const double bound = turn.angle() * std::abs(turn.axis().dot(d));
    EXPECT_GT(bound, 1e-3);  // the case is not degenerate
    EXPECT_LT(Eigen::AngleAxisd(kp.orientation(0, j)).angle(), 1.05 * bound) << SmplxJointName(j);
  }
  EXPECT_LT((kp.orientation(0, sj::kLeftWrist) - kp.orientation(0, sj::kLeftElbow)).norm(), 1e-12);
  // ...and an ankle keeps the source's orientation (feet are flat at rest in both skeletons).
  EXPECT_LT((kp.orientation(0, sj::kRightAnkle) - B.transpose()).norm(), 1e-12);
  // The rest skeleton is the source's bones held as SMPL-X's rest holds them: here exactly the
  // neutral skeleton, except the foot below the splayed shank's ankle (C = I at the ankle).
  for (int j = 0; j < kSmplxNumBodyJoints; ++j) {
    if (j == sj::kRightFoot) continue;
    EXPECT_LT((kp.skeleton().rest_position(j) - neutral.rest_position(j)).norm(), 1e-12)
        << SmplxJointName(j);
  }
  // Positions are the source's, untouched.
  EXPECT_LT((kp.position(0, sj::kLeftWrist) - rest[sj::kLeftWrist]).norm(), 1e-12);
}

TEST(JointMotionKeypointsTest, GapsAndBadValuesAreNamed) {
  testing::ScratchDir dir("jm_errors");
  const SkeletonMap map = IdentityMap(dir);
  io::JointMotion m;
  m.fps = 30;
  m.num_frames = 0;
  m.names = {"pelvis", "left_hip"};
  m.parents = {-1, 0};
  m.rest_p_WJ.resize(2, Eigen::Vector3d::Zero());
  EXPECT_THAT([&] { MapJointMotion(m, map, "two_joints.bvh"); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::AllOf(HasSubstr("two_joints.bvh"), HasSubstr("'right_wrist'"))));
}

}  // namespace
}  // namespace ikeer::retarget
