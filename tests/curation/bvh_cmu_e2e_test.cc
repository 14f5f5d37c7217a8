// Real motion capture end to end: the two CMU clips of ../shared/data/cmu_mocap (120 Hz BVH,
// the cgspeed skeleton) through the shipped configs/bvh_cmu_g1.yaml, and the demo's evaluation
// file pointed at them with `ikeer eval --set`. What the shipped job promises: every clip is
// kept whole or in trimmed pieces, each cut and each dropped piece naming its stage and reason;
// no kept sample violates a joint limit; G_MPJPE is reported; a clip without audio runs the
// whole pipeline with the energy-envelope loss skipped and Align/NCC NaN (null in JSON); the
// report says where the motion came from. Skipped when ../shared is not present.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/run_fixture.h"
#include "common/test_util.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

class CmuPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SharedDir().empty()) return;
    dir_ = new testing::ScratchDir("bvh_cmu");
    fs::create_directories(*dir_ / "corpus");
    for (const char* clip : {"01_01.bvh", "01_03.bvh"}) {
      fs::create_symlink(testing::SharedDir() / "data/cmu_mocap" / clip, *dir_ / "corpus" / clip);
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << "../shared not present: the CMU clips are not here";
  }
  static std::string Corpus() { return (*dir_ / "corpus").string(); }
  static testing::ScratchDir* dir_;
};
testing::ScratchDir* CmuPipelineTest::dir_ = nullptr;

TEST_F(CmuPipelineTest, BothClipsRunThroughTheShippedJob) {
  const fs::path out = *dir_ / "run";
  const testing::CommandResult r = testing::RunIkeer(
      "run " + (testing::SourceDir() / "configs/bvh_cmu_g1.yaml").string() +
      " --set corpus.path=" + Corpus() + " --out " + out.string() + " --progress none");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::map<std::string, int> kept_per_clip;
  for (const std::string& line : testing::ReadLines(out / "manifest.jsonl")) {
    const json s = json::parse(line);
    const std::string key = s.value("key", s["id"].get<std::string>());
    SCOPED_TRACE(key);
    ++kept_per_clip[s["id"].get<std::string>()];
    const json& m = s["metrics"];
    EXPECT_EQ(m["robot_attributes"]["joint_violation_frames"].get<double>(), 0.0);
    EXPECT_EQ(m["retarget_metrics"]["joint_violation_frames"].get<double>(), 0.0);
    const double g_mpjpe = m["retarget_metrics"]["g_mpjpe_m"].get<double>();
    EXPECT_TRUE(std::isfinite(g_mpjpe));
    EXPECT_GT(g_mpjpe, 0.0);
    EXPECT_LT(g_mpjpe, 0.08);
    // No audio: the loss is skipped and the audio metrics are NaN, written as null.
    EXPECT_EQ(m["ikeer_refine"]["energy_envelope_skipped"].get<double>(), 1.0);
    EXPECT_TRUE(m["retarget_metrics"]["ncc_robot"].is_null());
    EXPECT_TRUE(m["retarget_metrics"]["align_robot"].is_null());
    EXPECT_GE(s["frames"].get<int>(), 120);  // trim.min_piece_s = 4 s at 30 fps
    // Issue #13's promises on real mocap, per kept piece: soles on the floor while planted
    // (paper: 1.9 mm on BEAT2), no sliding on it, and a root that does not shake (the source's
    // own marker jitter gives 85-145 m/s^3 at the root; before root smoothing and pinning the
    // robot's hands and feet reached 360-590).
    EXPECT_LE(m["retarget_metrics"]["foot_contact_m"].get<double>(), 0.002);
    EXPECT_LE(m["retarget_metrics"]["skating_mps"].get<double>(), 0.03);
    EXPECT_LT(m["retarget_metrics"]["jerk_mps3"].get<double>(), 300.0);
    // The hands swing past the G1's wide hips (01_01 jumps): ik_init keeps them out and the
    // refinement keeps them within 1 cm (before the ik_init term: 2.3 cm; 5 cm with refinement
    // iterations raised, which pulled the popped path straight through the hip).
    EXPECT_LE(m["retarget_metrics"]["penetration_self_max_m"].get<double>(), 0.01);
    EXPECT_LE(m["ik_init"]["self_collision_depth_max_m"].get<double>(), 0.005);
  }
  // 01_01 is clean motion: nothing of it is cut (before ik_init's collision term, a hand deep
  // in the pelvis cut it in two).
  EXPECT_EQ(kept_per_clip["01_01"], 1);
  EXPECT_GE(kept_per_clip["01_01"], 1);
  EXPECT_GE(kept_per_clip["01_03"], 1);

  for (const char* id : {"01_01", "01_03"}) {
    SCOPED_TRACE(id);
    const json report =
        json::parse(testing::ReadTextFile(out / "reports" / (std::string(id) + ".json")));
    EXPECT_EQ(report["source"]["format"], "bvh");
    EXPECT_EQ(report["source"]["skeleton"], "cmu");
    EXPECT_EQ(report["source"]["fps"].get<double>(), 120.0);
    EXPECT_EQ(report["source"]["audio"], "");
    EXPECT_EQ(report["fps"].get<double>(), 30.0);
    EXPECT_THAT(report["decision"].get<std::string>(), ::testing::AnyOf("keep", "trimmed"));
    for (const json& stage : report["stages"]) {
      if (stage["stage"] == "human_plausibility" && stage["decision"] == "keep") {
        EXPECT_THAT(stage.value("details", ""), HasSubstr("not applicable"));
      }
    }
    if (report.contains("trim")) {
      for (const json& cut : report["trim"]["cuts"]) {
        EXPECT_FALSE(cut["stage"].get<std::string>().empty());
        EXPECT_FALSE(cut["reason"].get<std::string>().empty());
      }
      for (const json& piece : report["trim"]["rejected_pieces"]) {
        EXPECT_FALSE(piece["reason"].get<std::string>().empty()) << piece.dump();
      }
    }
  }
}

// The same clips onto the H1 (no wrists, single-axis ankles) and the T1, by configuration only:
// the robot and its SMPL-X keypoint map; the CMU skeleton map is the same for every robot.
TEST_F(CmuPipelineTest, TheClipsRetargetOntoTheH1AndT1ByConfiguration) {
  for (const auto& [robot, map] :
       {std::pair{"unitree_h1", "h1_smplx"}, {"booster_t1", "t1_smplx"}}) {
    SCOPED_TRACE(robot);
    const fs::path out = *dir_ / (std::string("run_") + robot);
    const testing::CommandResult r = testing::RunIkeer(
        "run " + (testing::SourceDir() / "configs/bvh_cmu_g1.yaml").string() +
        " --set corpus.path=" + Corpus() + " --set robot=" +
        (testing::SourceDir() / "configs/robots" / robot / "robot.yaml").string() +
        " --set retarget.keypoint_map=" +
        (testing::SourceDir() / "configs/keypoint_maps" / (std::string(map) + ".yaml")).string() +
        " --out " + out.string() + " --progress none");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    int kept = 0;
    for (const std::string& line : testing::ReadLines(out / "manifest.jsonl")) {
      const json s = json::parse(line);
      ++kept;
      EXPECT_EQ(s["metrics"]["retarget_metrics"]["joint_violation_frames"].get<double>(), 0.0);
      EXPECT_TRUE(std::isfinite(s["metrics"]["retarget_metrics"]["g_mpjpe_m"].get<double>()));
    }
    EXPECT_GE(kept, 1);
  }
}

TEST_F(CmuPipelineTest, OneEvaluationFileIsPointedAtTheClipsWithSet) {
  const fs::path out = *dir_ / "eval";
  const testing::CommandResult r = testing::RunIkeer(
      "eval " + (testing::SourceDir() / "configs/eval.yaml").string() +
      " --set corpus.format=bvh --set corpus.path=" + Corpus() + " --set corpus.skeleton_map=" +
      (testing::SourceDir() / "configs/skeleton_maps/cmu.yaml").string() +
      " --set corpus.unit_m=0.056444 --set corpus.fps=30 --out " + out.string() +
      " --progress none");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json table = json::parse(testing::ReadTextFile(out / "eval.json"));
  ASSERT_EQ(table["variants"].size(), 4u) << table.dump(1);
  EXPECT_GE(table["sequences"].get<int>(), 1);
  for (const json& row : table["variants"]) {
    SCOPED_TRACE(row.dump());
    const double g = row["g_mpjpe"].get<double>();
    EXPECT_GT(g, 0.0);
    EXPECT_LT(g, 0.08);
    EXPECT_TRUE(row["ncc"].is_null());  // no audio in mocap
  }
  EXPECT_THAT(testing::ReadTextFile(out / "eval.md"), HasSubstr("--set corpus.path="));
  // A key the evaluation file does not have is refused, naming it.
  const testing::CommandResult bad =
      testing::RunIkeer("eval " + (testing::SourceDir() / "configs/eval.yaml").string() +
                        " --set corpus.unit_m=0.1 --out " + out.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("corpus.unit_m"));
}

}  // namespace
}  // namespace ikeer
