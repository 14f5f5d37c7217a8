// The `human_plausibility` stage on demo corpora with known defects (the generator's
// defects.json is the oracle, also for the frames at fault: StageResult::bad_frames), and on a
// clean sequence changed in ways whose effect on each check can be derived by hand.
#include "filters/human_plausibility_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "io/beat2_corpus.h"
#include "retarget/rotation.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::filters {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::FrameRange;
using curation::Sequence;
using curation::StageResult;

class Pipeline {
 public:
  Pipeline() { curation::RegisterBuiltinStages(&registry_); }

  std::unique_ptr<curation::Stage> Make(
      const std::string& name, const std::map<std::string, curation::ParamValue>& overrides = {}) {
    const curation::StageInfo* info = registry_.Find(name);
    curation::Params p = curation::DefaultParams(info->params);
    for (const auto& [k, v] : overrides) p.Set(k, v, true);
    return info->create(p, resources_);
  }

 private:
  curation::StageRegistry registry_;
  curation::JobResources resources_;
};

// Makes a demo corpus with `--defect-fraction` (DemoCorpus() has no such option).
fs::path MakeCorpus(const fs::path& dir, int sequences, int seed, double fraction) {
  const testing::CommandResult r = testing::RunCommand(
      testing::IkeerBinary().string() + " make-demo-corpus --out " + dir.string() +
      " --sequences " + std::to_string(sequences) + " --seconds 8 --seed " + std::to_string(seed) +
      " --defect-fraction " + std::to_string(fraction));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir;
}

// The reason each generator defect must be dropped with.
const std::map<std::string, std::string>& ExpectedReasons() {
  static const std::map<std::string, std::string> m = {
      {"clean", ""},
      {"floating", "floating"},
      {"ground_penetration", "ground_penetration"},
      {"twisted_limb", "twisted_limb"},
      {"nan_frames", "non_finite"},
      {"root_teleport", "root_teleport"},
      {"missing_audio", "audio_missing"},
      {"length_mismatch", "audio_no_overlap"},
  };
  return m;
}

std::string Str(const std::vector<FrameRange>& rs) {
  std::string s;
  for (const FrameRange& r : rs) {
    s += " [" + std::to_string(r.begin) + "," + std::to_string(r.end) + ")";
  }
  return s.empty() ? " (none)" : s;
}

// The frames at fault cover [start, end) and stay within `slack` frames of it.
::testing::AssertionResult CoverAndStayNear(const std::vector<FrameRange>& bad, int start, int end,
                                            int slack) {
  std::vector<bool> covered(static_cast<size_t>(end), false);
  for (const FrameRange& r : bad) {
    if (r.begin < start - slack || r.end > end + slack) {
      return ::testing::AssertionFailure()
             << "range [" << r.begin << "," << r.end << ") strays from the defect [" << start << ","
             << end << ") by more than " << slack << " frames:" << Str(bad);
    }
    for (int t = std::max(r.begin, 0); t < std::min(r.end, end); ++t) covered[t] = true;
  }
  for (int t = start; t < end; ++t) {
    if (!covered[t]) {
      return ::testing::AssertionFailure() << "frame " << t << " of the defect [" << start << ","
                                           << end << ") is not at fault:" << Str(bad);
    }
  }
  return ::testing::AssertionSuccess();
}

// (seed, sequences). At fraction 0.5 every 16 sequences hold each of the eight kinds once; 48
// sequences cycle twisted_limb through all three limbs (elbow, knee, axial twist).
class DemoCorpusTest : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(DemoCorpusTest, EveryDefectIsDroppedWithItsReasonAndCleanIsKept) {
  const auto [seed, sequences] = GetParam();
  testing::ScratchDir scratch("human_plausibility");
  const fs::path corpus = MakeCorpus(scratch / "corpus", sequences, seed, 0.5);
  const auto truth = nlohmann::json::parse(testing::ReadTextFile(corpus / "defects.json"));
  const io::Beat2Corpus c = io::Beat2Corpus::Open(corpus.string());
  std::map<std::string, io::SequenceRef> refs;
  for (const auto& ref : c.sequences()) refs[ref.id] = ref;

  Pipeline pipeline;
  auto load = pipeline.Make("load");
  auto stage = pipeline.Make("human_plausibility");
  std::set<std::string> kinds_seen, limbs_seen;
  int clean = 0;
  for (const auto& d : truth["sequences"]) {
    const std::string id = d["id"], kind = d.value("defect", "clean");
    if (kind == "truncated_npz") continue;  // fails in load
    ASSERT_EQ(refs.count(id), 1u) << id;
    ASSERT_EQ(ExpectedReasons().count(kind), 1u) << "unknown defect kind " << kind;
    Sequence seq;
    seq.ref = refs[id];
    const StageResult l = load->Process(seq);
    ASSERT_EQ(l.decision, Decision::kKeep) << id << ": " << l.details;
    const StageResult r = stage->Process(seq);
    const std::string& want = ExpectedReasons().at(kind);
    kinds_seen.insert(kind);
    if (kind == "twisted_limb") limbs_seen.insert(d.value("limb", ""));
    if (want.empty()) {
      ++clean;
      EXPECT_EQ(r.decision, Decision::kKeep)
          << id << " (clean) dropped: " << r.reason << ": " << r.details;
    } else {
      EXPECT_EQ(r.decision, Decision::kDrop) << id << " (" << kind << ") kept";
      EXPECT_EQ(r.reason, want) << id << " (" << kind << ", " << d.value("limb", "")
                                << "): " << r.details;
      EXPECT_FALSE(r.details.empty());
      EXPECT_FALSE(r.metrics.empty());
      // Motion-level defects carry the frames at fault (ramps + 1 s of slack); file-level ones
      // concern the whole sequence.
      if (kind == "missing_audio" || kind == "length_mismatch") {
        EXPECT_TRUE(r.bad_frames.empty()) << id << " (" << kind << "):" << Str(r.bad_frames);
      } else {
        const int slack = static_cast<int>(std::lround((d.value("ramp_s", 0.0) + 1.0) * 30.0));
        EXPECT_TRUE(CoverAndStayNear(r.bad_frames, d["frame_start"], d["frame_end"], slack))
            << id << " (" << kind << " " << d.value("limb", "") << ")";
      }
      if (kind == "nan_frames") {
        EXPECT_EQ(Str(r.bad_frames), Str({{d["frame_start"], d["frame_end"]}})) << id;
      }
    }
  }
  EXPECT_GE(clean, 5);
  EXPECT_EQ(kinds_seen.size(), 8u);  // all seven checked defect kinds, and clean
  if (sequences >= 48) {
    EXPECT_EQ(limbs_seen.size(), 3u);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, DemoCorpusTest,
                         ::testing::Values(std::pair{1234, 16}, std::pair{98765, 48}));

// A clean demo sequence after `load`, changed by each test.
class ModifiedSequenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new testing::ScratchDir("human_plausibility_mod");
    const fs::path corpus = MakeCorpus(*scratch_ / "corpus", 2, 5, 0.0);
    const io::Beat2Corpus c = io::Beat2Corpus::Open(corpus.string());
    Pipeline p;
    clean_ = new Sequence;
    clean_->ref = c.sequences().front();
    ASSERT_EQ(p.Make("load")->Process(*clean_).decision, Decision::kKeep);
  }
  static void TearDownTestSuite() {
    delete clean_;
    delete scratch_;
  }

  StageResult Run(Sequence seq, const std::map<std::string, curation::ParamValue>& overrides = {}) {
    return pipeline_.Make("human_plausibility", overrides)->Process(seq);
  }

  static testing::ScratchDir* scratch_;
  static Sequence* clean_;
  Pipeline pipeline_;
};
testing::ScratchDir* ModifiedSequenceTest::scratch_ = nullptr;
Sequence* ModifiedSequenceTest::clean_ = nullptr;

TEST_F(ModifiedSequenceTest, CleanIsKeptWithGroundAtTheGeneratorFloor) {
  const StageResult r = Run(*clean_);
  ASSERT_EQ(r.decision, Decision::kKeep) << r.reason << ": " << r.details;
  // The generator puts the lowest foot joint exactly on its floor (0 m) in every frame.
  EXPECT_NEAR(r.metrics.at("ground_z_m"), 0.0, 1e-6);
  EXPECT_NEAR(r.metrics.at("float_height_max_m"), 0.0, 1e-6);
}

TEST_F(ModifiedSequenceTest, RaisingEveryFrameMovesTheGroundNotTheVerdict) {
  Sequence s = *clean_;
  s.motion->trans.col(1).array() += 0.3;  // SMPL-X Y = robot Z
  const StageResult base = Run(*clean_), r = Run(s);
  ASSERT_EQ(r.decision, Decision::kKeep) << r.reason << ": " << r.details;
  EXPECT_NEAR(r.metrics.at("ground_z_m"), base.metrics.at("ground_z_m") + 0.3, 1e-9);
  EXPECT_NEAR(r.metrics.at("pelvis_height_min_m"), base.metrics.at("pelvis_height_min_m"), 1e-9);
}

TEST_F(ModifiedSequenceTest, NonFiniteNamesTheFirstBadFrame) {
  Sequence s = *clean_;
  s.motion->trans(41, 2) = std::numeric_limits<double>::infinity();
  s.motion->poses(17, 60) = std::numeric_limits<double>::quiet_NaN();
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "non_finite");
  EXPECT_EQ(r.metrics.at("first_bad_frame"), 17.0);  // poses are checked before trans
  EXPECT_THAT(r.details, ::testing::HasSubstr("frame 17"));
}

TEST_F(ModifiedSequenceTest, FileLevelChecks) {
  {
    Sequence s = *clean_;
    s.motion->poses.conservativeResize(50, Eigen::NoChange);
    s.motion->trans.conservativeResize(50, Eigen::NoChange);
    EXPECT_EQ(Run(s).reason, "too_short");
    EXPECT_EQ(Run(s, {{"min_frames", int64_t{50}}}).decision, Decision::kKeep);
  }
  {
    Sequence s = *clean_;
    s.motion->fps = 25.0;
    EXPECT_EQ(Run(s).reason, "frame_rate_mismatch");
  }
  {
    Sequence s = *clean_;
    s.has_audio = false;
    EXPECT_EQ(Run(s).reason, "audio_missing");
  }
  {
    Sequence s = *clean_;
    for (float& x : s.audio.samples) x *= 1e-5f;  // -100 dB
    const StageResult r = Run(s);
    EXPECT_EQ(r.reason, "audio_silent");
    EXPECT_NEAR(r.metrics.at("audio_rms"), Run(*clean_).metrics.at("audio_rms") * 1e-5, 1e-9);
  }
  {
    Sequence s = *clean_;
    s.audio_overlap_s = 0.5 * s.motion->duration_s();
    const StageResult r = Run(s);
    EXPECT_EQ(r.reason, "audio_no_overlap");
    EXPECT_NEAR(r.metrics.at("audio_overlap_frac"), 0.5, 1e-12);
  }
}

TEST_F(ModifiedSequenceTest, RootJerkOfAVibrationMatchesItsClosedForm) {
  // trans.x += a sin(ω t): the third difference of a sampled sinusoid has amplitude
  // a (2 sin(ω/2))³ per frame³, and the mean of |sin| over many periods is 2/π.
  Sequence s = *clean_;
  const double a = 0.002, f = 7.0, fps = s.fps();
  const double w = 2 * M_PI * f / fps;
  for (int t = 0; t < s.frames(); ++t) s.motion->trans(t, 0) += a * std::sin(w * t);
  const double expected = a * std::pow(2 * std::sin(w / 2), 3) * std::pow(fps, 3) * 2 / M_PI;
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "root_jerk") << r.details;
  // The clean sway adds a little (vector norm, not the x component alone).
  EXPECT_NEAR(r.metrics.at("root_jerk_mps3"), expected, 0.1 * expected);
  EXPECT_GT(expected, 50.0);
}

TEST_F(ModifiedSequenceTest, PelvisHeightBoundsAreParameters) {
  const StageResult clean = Run(*clean_);
  const double h = clean.metrics.at("pelvis_height_min_m");
  const double top = clean.metrics.at("pelvis_height_max_m");
  EXPECT_GT(h, 0.6);
  EXPECT_LT(h, 1.5);
  ASSERT_GT(top, h);  // the pelvis sways
  EXPECT_EQ(Run(*clean_, {{"min_pelvis_height_m", h + 0.01}}).reason, "pelvis_height");
  // With the bound between the lowest and the highest pelvis, the frames at fault are some of
  // the take, not all of it, and the lowest frame is one of them.
  const StageResult r = Run(*clean_, {{"min_pelvis_height_m", 0.5 * (h + top)}});
  ASSERT_EQ(r.reason, "pelvis_height");
  const std::string lowest = r.details.substr(r.details.find("at frame ") + 9);
  const int low_frame = std::stoi(lowest);
  int at_fault = 0;
  bool has_lowest = false;
  for (const FrameRange& f : r.bad_frames) {
    at_fault += f.size();
    has_lowest |= f.begin <= low_frame && low_frame < f.end;
  }
  EXPECT_GT(at_fault, 0);
  EXPECT_LT(at_fault, clean_->frames());
  EXPECT_TRUE(has_lowest) << r.details << ":" << Str(r.bad_frames);
}

TEST_F(ModifiedSequenceTest, TeleportSpeedIsTheJumpTimesTheFrameRate) {
  Sequence s = *clean_;
  for (int t = 100; t < 103; ++t) s.motion->trans(t, 2) += 1.0;  // SMPL-X Z = robot X
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "root_teleport");
  EXPECT_NEAR(r.metrics.at("root_speed_max_mps"), 1.0 * s.fps(), 0.05 * s.fps());
  // Fast steps 99 -> 100 and 102 -> 103: both frames of each, and the frame between.
  EXPECT_EQ(Str(r.bad_frames), Str({{99, 104}}));
}

TEST_F(ModifiedSequenceTest, NonFiniteFramesAreTheFramesAtFault) {
  Sequence s = *clean_;
  s.motion->poses(30, 7) = std::numeric_limits<double>::quiet_NaN();
  s.motion->trans.row(31).setConstant(std::numeric_limits<double>::infinity());
  s.motion->trans(90, 1) = std::numeric_limits<double>::quiet_NaN();
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "non_finite");
  EXPECT_EQ(Str(r.bad_frames), Str({{30, 32}, {90, 91}}));
}

TEST_F(ModifiedSequenceTest, ArmTwistedPastPiIsAtFaultOnEveryFrameItStaysThere) {
  // The generator's arm_axial_twist at its largest (4.4 rad): on the plateau the twist reads
  // 4.4 − 2π ≈ −1.88 rad in any single frame, inside max_axial_twist_rad; unwrapped over time
  // it is 4.4 rad. Twists about one axis add, so the measured twist is the clean one + 4.4.
  namespace sj = retarget::smplx_joint;
  Sequence s = *clean_;
  const double magnitude = 4.4;
  const int start = 90, end = 150, ramp = 6;
  const Eigen::Vector3d axis =
      retarget::SmplxSkeleton::Neutral().rest_offset(sj::kLeftElbow).normalized();
  for (int t = start - ramp; t < end + ramp; ++t) {
    const double w = t < start  ? 0.5 - 0.5 * std::cos(M_PI * (t - start + ramp) / ramp)
                     : t >= end ? 0.5 - 0.5 * std::cos(M_PI * (end + ramp - 1 - t) / ramp)
                                : 1.0;
    const Eigen::Vector3d aa = s.motion->poses.block<1, 3>(t, 3 * sj::kLeftShoulder).transpose();
    const Eigen::Matrix3d R = retarget::AxisAngleToRotation(aa) *
                              Eigen::AngleAxisd(w * magnitude, axis).toRotationMatrix();
    s.motion->poses.block<1, 3>(t, 3 * sj::kLeftShoulder) =
        retarget::RotationToAxisAngle(R).transpose();
  }
  const double clean_twist = Run(*clean_).metrics.at("axial_twist_max_rad");
  ASSERT_LT(clean_twist, 1.0);
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "twisted_limb") << r.details;
  EXPECT_NEAR(r.metrics.at("axial_twist_max_rad"), magnitude, clean_twist + 1e-6);
  EXPECT_TRUE(CoverAndStayNear(r.bad_frames, start, end, ramp));
}

TEST_F(ModifiedSequenceTest, RootJerkFaultsAreTheShakyStretch) {
  // A 7 Hz, 1 cm shake on frames [90, 150) only: its own mean jerk is ~410 m/s^3 (closed form
  // above), the whole take's ~100. Windows of 1 s reach 50 m/s^3 once ~4 of their 30 frames
  // shake, so the frames at fault start at most 30 frames before the shake and end at most 33
  // after it (a third difference reaches 3 frames ahead).
  Sequence s = *clean_;
  const double a = 0.01, w = 2 * M_PI * 7.0 / s.fps();
  for (int t = 90; t < 150; ++t) s.motion->trans(t, 0) += a * std::sin(w * (t - 90));
  const StageResult r = Run(s);
  ASSERT_EQ(r.reason, "root_jerk") << r.details;
  ASSERT_EQ(r.bad_frames.size(), 1u) << Str(r.bad_frames);
  EXPECT_GE(r.bad_frames[0].begin, 60);
  EXPECT_LE(r.bad_frames[0].begin, 90);
  EXPECT_GE(r.bad_frames[0].end, 150);
  EXPECT_LE(r.bad_frames[0].end, 183);
}

TEST_F(ModifiedSequenceTest, FileLevelDropsCarryNoFrames) {
  Sequence s = *clean_;
  s.has_audio = false;
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "audio_missing");
  EXPECT_TRUE(r.bad_frames.empty());
}

}  // namespace
}  // namespace ikeer::filters
