// The `human_plausibility` stage on demo corpora with known defects (the generator's
// defects.json is the oracle), and on a clean sequence changed in ways whose effect on each
// check can be derived by hand.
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
#include "curation/stages/builtin_stages.h"
#include "io/beat2_corpus.h"

namespace ikeer::filters {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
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
  const double h = Run(*clean_).metrics.at("pelvis_height_min_m");
  EXPECT_GT(h, 0.6);
  EXPECT_LT(h, 1.5);
  EXPECT_EQ(Run(*clean_, {{"min_pelvis_height_m", h + 0.01}}).reason, "pelvis_height");
}

TEST_F(ModifiedSequenceTest, TeleportSpeedIsTheJumpTimesTheFrameRate) {
  Sequence s = *clean_;
  for (int t = 100; t < 103; ++t) s.motion->trans(t, 2) += 1.0;  // SMPL-X Z = robot X
  const StageResult r = Run(s);
  EXPECT_EQ(r.reason, "root_teleport");
  EXPECT_NEAR(r.metrics.at("root_speed_max_mps"), 1.0 * s.fps(), 0.05 * s.fps());
}

}  // namespace
}  // namespace ikeer::filters
