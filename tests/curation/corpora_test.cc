// AMASS and BVH corpora through the engine's stages: listing folder trees (ids, tags, audio
// beside), a BVH with the format's quirks loaded through `load` (warning kept, rate resampled,
// skeleton named), the job config's corpus rules, and AMASS SMPL-X and SMPL+H files retargeting
// to the same G1 motion as the BEAT2 file of the same pose. Oracles: the numpy-written fixtures'
// known relation (AMASS = the BEAT2 motion turned into a Z-up world), hand-written BVH offsets,
// and the job loader's documented keys.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <sstream>

#include "common/amass_fixtures.h"
#include "common/stage_harness.h"
#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/core/sequence.h"
#include "curation/job_config.h"
#include "curation/open_job.h"
#include "io/amass_corpus.h"
#include "io/bvh_corpus.h"
#include "io/corpus.h"
#include "retarget/skeleton_map.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::Sequence;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

void Touch(const fs::path& p, const std::string& text = "x") {
  fs::create_directories(p.parent_path());
  testing::WriteTextFile(p, text);
}

TEST(MotionFileListingTest, IdsComeFromRelativePathsAndAudioOnlyWhenBeside) {
  testing::ScratchDir dir("listing");
  Touch(dir / "CMU/01/01_01_poses.npz");
  Touch(dir / "CMU/01/01_01_poses.wav");
  Touch(dir / "CMU/01/shape.npz");
  Touch(dir / "BMLrub/rub.001/walk.NPZ");
  Touch(dir / "top.npz");
  Touch(dir / "notes.txt");
  std::vector<std::string> problems;
  const std::vector<io::SequenceRef> refs =
      io::ListMotionFiles(dir.path().string(), ".npz", &problems);
  std::vector<std::string> ids;
  for (const auto& r : refs) ids.push_back(r.id);
  EXPECT_THAT(
      ids, ElementsAre("BMLrub__rub_001__walk", "CMU__01__01_01_poses", "CMU__01__shape", "top"));
  EXPECT_TRUE(problems.empty());
  const io::SequenceRef& take = refs[1];
  EXPECT_EQ(take.Tag("dataset"), "CMU");
  EXPECT_EQ(take.Tag("speaker"), "01");
  EXPECT_EQ(take.split, "unknown");
  EXPECT_EQ(take.audio_path, (dir / "CMU/01/01_01_poses.wav").string());
  EXPECT_EQ(refs[0].audio_path, "");  // no WAV beside it: no audio, not a missing file
  EXPECT_EQ(refs[3].Tag("dataset"), "");

  // AMASS leaves out the per-subject shape files (betas only, no motion).
  const io::AmassCorpus amass = io::AmassCorpus::Open(dir.path().string());
  ASSERT_EQ(amass.sequences().size(), 3u);
  for (const auto& r : amass.sequences()) EXPECT_NE(r.id, "CMU__01__shape");

  // Two files with one id: the second in path order is named, not silently lost.
  Touch(dir / "a.b.npz");
  Touch(dir / "a_b.npz");
  problems.clear();
  const auto again = io::ListMotionFiles(dir.path().string(), ".npz", &problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("a_b.npz"));
  EXPECT_THAT(problems[0], HasSubstr("left out"));
}

// A BVH with the format's quirks: CRLF, joint names with colons and spaces, a ZXY-order joint,
// a 6-channel root, End Sites, and a Frames: header that says 5 where 8 rows follow. Offsets in
// centimetres.
constexpr char kQuirkyBvh[] =
    "HIERARCHY\r\nROOT mixamorig:Hips\r\n{\r\n  OFFSET 0 90 0\r\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\r\n"
    "  JOINT \"Left Leg\"\r\n  {\r\n    OFFSET 10 -40 0\r\n    CHANNELS 3 Zrotation Xrotation "
    "Yrotation\r\n    End Site\r\n    {\r\n      OFFSET 0 -45 0\r\n    }\r\n  }\r\n}\r\n"
    "MOTION\r\nFrames: 5\r\nFrame Time: 0.0083333\r\n";

std::string QuirkyBvhText() {
  std::string s = kQuirkyBvh;
  for (int t = 0; t < 8; ++t) {
    std::ostringstream row;
    row << 0.1 * t << " 90 " << -0.2 * t << " 0 0 " << 2.0 * t << " " << 5.0 * t << " 0 0\r\n";
    s += row.str();
  }
  return s;
}

TEST(BvhCorpusTest, LoadsAQuirkyFileAndKeepsTheHeaderWarning) {
  testing::ScratchDir dir("bvh_corpus");
  Touch(dir / "session 1/take:1.bvh", QuirkyBvhText());
  io::CorpusOptions o;
  o.unit_m = 0.01;
  const std::unique_ptr<io::Corpus> corpus =
      io::BuiltinCorpora().Open("bvh", dir.path().string(), o);
  ASSERT_EQ(corpus->sequences().size(), 1u);
  const io::SequenceRef& ref = corpus->sequences()[0];
  EXPECT_EQ(ref.id, "session 1__take:1");
  std::string sha;
  const io::SourceMotion m = corpus->LoadSource(ref, &sha);
  ASSERT_TRUE(m.joints.has_value());
  EXPECT_FALSE(m.smplx.has_value());
  EXPECT_EQ(sha.size(), 64u);
  EXPECT_EQ(m.joints->num_frames, 8);  // the rows, not the header
  EXPECT_DOUBLE_EQ(m.joints->fps, 120.0);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_THAT(m.warnings[0], HasSubstr("Frames: 5"));
  // Rest pose from the offsets in metres, Y-up file -> Z-up W (x_W = z_B, y_W = x_B, z_W = y_B).
  ASSERT_EQ(m.joints->rest_p_WJ.size(), 3u);
  EXPECT_TRUE(m.joints->rest_p_WJ[1].isApprox(Eigen::Vector3d(0, 0.10, 0.50), 1e-12));
  EXPECT_TRUE(m.joints->rest_p_WJ[2].isApprox(Eigen::Vector3d(0, 0.10, 0.05), 1e-12));

  // Through the load stage: resampled to the job's rate, skeleton and warning recorded.
  testing::StageHarness harness;
  auto skeleton = std::make_shared<retarget::SkeletonMap>(
      retarget::SkeletonMap::Load(testing::SourceDir() / "configs/skeleton_maps/cmu.yaml"));
  harness.mutable_resources().corpus =
      std::shared_ptr<const io::Corpus>(corpus.get(), [](auto*) {});
  harness.mutable_resources().skeleton_map = skeleton;
  harness.mutable_resources().target_fps = 30;
  Sequence seq;
  seq.ref = ref;
  const curation::StageResult r = harness.Make("load")->Process(seq);
  ASSERT_EQ(r.decision, Decision::kKeep) << r.details;
  EXPECT_THAT(r.details, HasSubstr("Frames: 5"));
  EXPECT_EQ(seq.source_format, "bvh");
  EXPECT_EQ(seq.source_skeleton, "cmu");
  EXPECT_DOUBLE_EQ(seq.source_fps, 120.0);
  EXPECT_DOUBLE_EQ(seq.fps(), 30.0);
  EXPECT_EQ(seq.frames(), 2);  // source frames 0 and 4 of 0..7
  EXPECT_FALSE(seq.has_audio);
  EXPECT_EQ(r.metrics.at("source_fps"), 120.0);
  // This skeleton lacks the map's joints: human_fk names the gaps (the engine records the Error
  // as the sequence's failure).
  EXPECT_THAT([&] { harness.Make("human_fk")->Process(seq); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::AllOf(HasSubstr("does not cover"), HasSubstr("LeftUpLeg"))));
}

TEST(BvhCorpusTest, OptionsAreCheckedWhenTheCorpusOpens) {
  testing::ScratchDir dir("bvh_options");
  io::CorpusOptions o;
  EXPECT_THAT([&] { io::BvhCorpus::Open(dir.path().string(), o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("unit_m")));
  o.unit_m = 0.01;
  o.up = "+y";
  o.forward = "+y";
  EXPECT_THROW(io::BvhCorpus::Open(dir.path().string(), o), Error);
  o.forward = "sideways";
  EXPECT_THAT([&] { io::BvhCorpus::Open(dir.path().string(), o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("corpus.forward")));
}

class CorpusConfigTest : public ::testing::Test {
 protected:
  // LoadJobConfig's problems for a job whose corpus section is `corpus` (flow YAML).
  std::string Problems(const std::string& corpus) {
    const fs::path job = dir_ / "job.yaml";
    testing::WriteTextFile(job, "corpus: " + corpus + "\nstages: [load]\n");
    try {
      const curation::JobRegistries registries = curation::BuiltinRegistries();
      curation::LoadJobConfig(job.string(), {}, registries.stages);
    } catch (const curation::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  testing::ScratchDir dir_{"corpus_config"};
};

TEST_F(CorpusConfigTest, EachFormatsKeysAreCheckedBeforeAnyWork) {
  testing::WriteTextFile(dir_ / "cmu.yaml", "skeleton: cmu\njoints: {pelvis: Hips}\n");
  EXPECT_EQ(Problems("{format: bvh, path: ., skeleton_map: cmu.yaml, unit_m: 0.01, fps: 30}"), "");
  EXPECT_EQ(Problems("{format: amass, path: ., fps: 30}"), "");
  EXPECT_THAT(Problems("{format: bvh, path: ., unit_m: 0.01}"), HasSubstr("corpus.skeleton_map"));
  EXPECT_THAT(Problems("{format: bvh, path: ., skeleton_map: cmu.yaml}"),
              HasSubstr("corpus.unit_m"));
  EXPECT_THAT(Problems("{format: bvh, path: ., skeleton_map: none.yaml, unit_m: 1}"),
              HasSubstr("file not found"));
  EXPECT_THAT(Problems("{format: bvh, path: ., skeleton_map: cmu.yaml, unit_m: 1, up: +q}"),
              HasSubstr("corpus.up"));
  EXPECT_THAT(Problems("{format: beat2, path: ., unit_m: 0.01}"),
              HasSubstr("only a bvh corpus takes this"));
  EXPECT_THAT(Problems("{format: fbx, path: .}"), HasSubstr("corpus.format"));
  EXPECT_THAT(Problems("{format: amass, path: ., fps: -1}"), HasSubstr("corpus.fps"));
}

// The BEAT2 file and the two AMASS files hold one motion (amass_fixtures.h); each, loaded
// through its corpus and retargeted by the same stages, must give the same G1 trajectory.
TEST(AmassRetargetTest, SmplxAndSmplhFilesGiveTheBeat2FilesG1Motion) {
  testing::ScratchDir dir("amass_retarget");
  const Eigen::Vector3d J0 = retarget::SmplxSkeleton::Neutral().rest_position(0);
  std::ostringstream args;
  args.precision(17);
  args << dir.path().string() << " " << J0.x() << " " << J0.y() << " " << J0.z();
  const auto py = testing::RunPython(testing::kAmassFixturesPy, args.str());
  ASSERT_EQ(py.exit_code, 0) << py.output;

  testing::StageHarness harness;
  const std::vector<std::string> stages = {"load", "human_fk", "retarget_targets", "ik_init"};
  auto run = [&](const std::string& file) {
    Sequence seq;
    seq.ref.id = fs::path(file).stem().string();
    seq.ref.motion_path = (dir / file).string();
    for (const std::string& name : stages) {
      const curation::StageResult r = harness.Make(name)->Process(seq);
      EXPECT_EQ(r.decision, Decision::kKeep) << file << " " << name << ": " << r.details;
    }
    return seq;
  };
  const Sequence beat2 = run("beat2.npz");  // no corpus: the BEAT2 reader of the ref's path
  std::shared_ptr<const io::Corpus> amass =
      std::make_shared<io::AmassCorpus>(io::AmassCorpus::Open(dir.path().string()));
  harness.mutable_resources().corpus = amass;
  for (const std::string file : {"amass_smplx.npz", "amass_smplh.npz"}) {
    SCOPED_TRACE(file);
    const Sequence seq = run(file);
    EXPECT_EQ(seq.source_format, "amass");
    EXPECT_EQ(seq.source_skeleton, file == std::string("amass_smplx.npz") ? "smplx" : "smplh");
    ASSERT_EQ(seq.robot.frames(), beat2.robot.frames());
    ASSERT_GT(seq.robot.frames(), 1);
    EXPECT_LT((seq.robot.q - beat2.robot.q).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((seq.robot.p_WR - beat2.robot.p_WR).cwiseAbs().maxCoeff(), 1e-6);
    for (int t = 0; t < seq.robot.frames(); ++t) {
      EXPECT_LT(seq.robot.R_WR[t].angularDistance(beat2.robot.R_WR[t]), 1e-6) << t;
    }
  }
  // The motion is not trivial: the G1 moves between frames.
  EXPECT_GT((beat2.robot.q.row(3) - beat2.robot.q.row(0)).cwiseAbs().maxCoeff(), 0.1);
}

}  // namespace
}  // namespace ikeer
