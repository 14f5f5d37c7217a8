// Tests of io/amass_motion: numpy writes AMASS-layout files as the real releases do (SMPL-X
// with `mocap_frame_rate`, SMPL+H with `mocap_framerate` as a float, gender as str or bytes,
// object and Fortran-order members beside the ones read) for a known pose, plus the BEAT2
// (Y-up) file of the same motion. Oracles: the hand-derived meaning of AMASS's standing
// root_orient (+90 deg about X: subject upright, facing +X_W, left at +Y_W in the robot frame),
// and human FK of the BEAT2 file, which the converted AMASS motions must reproduce exactly.
#include "io/amass_motion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <sstream>
#include <string>

#include "common/amass_fixtures.h"
#include "common/test_util.h"
#include "io/beat2_corpus.h"
#include "io/error.h"
#include "retarget/human_fk.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::io {
namespace {

using ::ikeer::testing::RunPython;
using ::ikeer::testing::ScratchDir;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
namespace sj = retarget::smplx_joint;

class AmassMotionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("amass");
    const Eigen::Vector3d J0 = retarget::SmplxSkeleton::Neutral().rest_position(0);
    std::ostringstream args;
    args.precision(17);
    args << dir_->path().string() << " " << J0.x() << " " << J0.y() << " " << J0.z();
    const auto r = RunPython(testing::kAmassFixturesPy, args.str());
    log_ = new std::string(r.output);
    ok_ = r.exit_code == 0 && r.output.find("fixtures ok") != std::string::npos;
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete log_;
  }
  void SetUp() override { ASSERT_TRUE(ok_) << *log_; }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  static ScratchDir* dir_;
  static std::string* log_;
  static bool ok_;
};
ScratchDir* AmassMotionTest::dir_ = nullptr;
std::string* AmassMotionTest::log_ = nullptr;
bool AmassMotionTest::ok_ = false;

TEST_F(AmassMotionTest, ReadsSmplxAndSmplhWithTheirQuirks) {
  const SmplxMotion x = LoadAmassMotion(Path("amass_smplx.npz"));
  const SmplxMotion h = LoadAmassMotion(Path("amass_smplh.npz"));
  EXPECT_EQ(x.source_skeleton, SmplSkeleton::kSmplx);
  EXPECT_EQ(h.source_skeleton, SmplSkeleton::kSmplh);
  EXPECT_EQ(x.model, "smplx");
  EXPECT_EQ(h.model, "smplh");
  EXPECT_EQ(x.up_axis, UpAxis::kZ);
  EXPECT_EQ(h.up_axis, UpAxis::kZ);
  EXPECT_EQ(x.fps, 60.0);
  EXPECT_EQ(h.fps, 60.0000458);
  EXPECT_EQ(x.gender, "male");
  EXPECT_EQ(h.gender, "female");  // bytes b'female'
  EXPECT_EQ(x.betas.size(), 16);
  EXPECT_EQ(h.betas.size(), 10);
  ASSERT_EQ(x.frames(), 4);
  ASSERT_EQ(h.poses.cols(), 165);
  // SMPL+H widened: jaw and eyes zero, body and hands where SMPL-X has them.
  EXPECT_TRUE(h.poses.middleCols(66, 9).isZero(0));
  EXPECT_EQ(h.poses, x.poses);
  EXPECT_EQ(h.trans, x.trans);
  // Same file through the one-read archive.
  const NpzArchive npz = NpzArchive::Open(Path("amass_smplh.npz"));
  EXPECT_EQ(LoadAmassMotion(npz).poses, h.poses);
}

// The up-axis rule on a known pose: AMASS's root_orient of +90 deg about X with the body at
// rest stands the subject up in the Z-up world; in the robot frame that subject is upright,
// faces +X and has its left at +Y (R_WA = Rz(+90 deg)), and its pelvis is at R_WA J0.
TEST_F(AmassMotionTest, StandingRootOrientIsUprightInTheRobotFrame) {
  const Eigen::Vector3d J0 = retarget::SmplxSkeleton::Neutral().rest_position(0);
  SmplxMotion m = LoadAmassMotion(Path("amass_smplx.npz"));
  m.poses.row(0).setZero();
  m.poses(0, 0) = M_PI / 2;
  m.trans.row(0).setZero();
  const SmplxMotion y = AmassZUpToYUp(m, J0);
  EXPECT_EQ(y.up_axis, UpAxis::kY);
  EXPECT_LT(y.poses.row(0).head<3>().norm(), 1e-12);  // root back to SMPL-X's rest
  const retarget::HumanKeypoints kp =
      retarget::ComputeHumanKeypoints(y, retarget::SmplxSkeleton::Neutral(), {});
  Eigen::Matrix3d R_WA;
  R_WA << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // Rz(+90 deg), by hand
  EXPECT_LT((kp.position(0, sj::kPelvis) - R_WA * J0).norm(), 1e-12);
  EXPECT_LT((kp.orientation(0, sj::kPelvis) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Eigen::Vector3d pelvis = kp.position(0, sj::kPelvis);
  EXPECT_GT(kp.position(0, sj::kHead).z() - pelvis.z(), 0.4);      // upright
  EXPECT_GT(kp.position(0, sj::kLeftHip).y() - pelvis.y(), 0.03);  // left is +Y
  EXPECT_LT(kp.position(0, sj::kRightHip).y() - pelvis.y(), -0.03);
  EXPECT_GT(kp.position(0, sj::kLeftFoot).x() - kp.position(0, sj::kLeftAnkle).x(),
            0.05);  // toes +X
  EXPECT_NEAR(ZUpToYUpRotation().determinant(), 1.0, 1e-15);
}

// SMPL-X and SMPL+H AMASS files of a motion, converted, give the joints of its BEAT2 file.
TEST_F(AmassMotionTest, ConvertedAmassMatchesTheBeat2FileJointForJoint) {
  const retarget::SmplxSkeleton& sk = retarget::SmplxSkeleton::Neutral();
  const SmplxMotion beat2 = Beat2Corpus::LoadMotion(Path("beat2.npz"));
  const retarget::HumanKeypoints ref = retarget::ComputeHumanKeypoints(beat2, sk, {});
  for (const char* file : {"amass_smplx.npz", "amass_smplh.npz"}) {
    SCOPED_TRACE(file);
    const SmplxMotion y = AmassZUpToYUp(LoadAmassMotion(Path(file)), sk.rest_position(0));
    const retarget::HumanKeypoints kp = retarget::ComputeHumanKeypoints(y, sk, {});
    ASSERT_EQ(kp.num_frames(), ref.num_frames());
    double worst = 0, worst_R = 0;
    for (int t = 0; t < kp.num_frames(); ++t) {
      for (int j : kp.joints()) {
        worst = std::max(worst, (kp.position(t, j) - ref.position(t, j)).norm());
        worst_R = std::max(worst_R, (kp.orientation(t, j) - ref.orientation(t, j)).norm());
      }
    }
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(worst_R, 1e-9);
  }
  // Converting a Y-up motion is the identity.
  EXPECT_EQ(AmassZUpToYUp(beat2, sk.rest_position(0)).trans, beat2.trans);
}

TEST_F(AmassMotionTest, InvalidFilesGiveClearErrors) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"width.npz",
       {"member 'poses' has shape (4, 100)", "expected shape (T, 165) (SMPL-X) or (T, 156)"}},
      {"pickled_gender.npz", {"member 'gender' is a pickled object array", "expected a string"}},
      {"pickled_poses.npz", {"member 'poses' is a pickled object array", "(T, 156)"}},
      {"no_rate.npz", {"no frame rate", "mocap_framerate"}},
      {"rates_disagree.npz", {"mocap_frame_rate = 30 and mocap_framerate = 60 disagree"}},
      {"zero_rate.npz", {"mocap_framerate = 0 is not a frame rate"}},
      {"frames.npz", {"'poses' has 4 frames but 'trans' has 2"}},
      {"gender_value.npz", {"member 'gender' is 'robot'", "'male', 'female' or 'neutral'"}},
      {"betas_shape.npz", {"member 'betas' has shape (2, 3, 4)"}},
      {"no_trans.npz", {"member 'trans' is missing"}},
  };
  for (const auto& [file, parts] : cases) {
    SCOPED_TRACE(file);
    try {
      LoadAmassMotion(Path(file));
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(Path(file)));
      for (const std::string& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
    }
  }
  EXPECT_THROW(LoadAmassMotion(Path("frames.npz")), MotionShapeError);
  EXPECT_THAT([&] { LoadAmassMotion(Path("absent.npz")); },
              ThrowsMessage<Error>(AllOf(HasSubstr("absent.npz"), HasSubstr("cannot open"))));
}

}  // namespace
}  // namespace ikeer::io
