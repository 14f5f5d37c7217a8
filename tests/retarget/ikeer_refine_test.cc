// The ikeer_refine stage on a demo sequence: the refinement raises the energy alignment over
// ik_init (measured by the retarget_metrics stage, not by the refinement's own cost), keeps
// every joint inside the URDF limits, and stitches windows without seams; job-file errors in
// `losses` name their key; every shipped config loads; a loss plug-in changes the output.
#include "retarget/stages/ikeer_refine_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/run_fixture.h"
#include "common/stage_harness.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/job_config.h"
#include "io/beat2_corpus.h"
#include "io/npy.h"
#include "retarget/robot_description.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/refine_solver.h"

namespace ikeer::retarget {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::Params;
using curation::Sequence;
using ::testing::HasSubstr;

constexpr int kSequences = 3;
constexpr double kSeconds = 8.0;
constexpr int kSeed = 31;

fs::path Corpus() { return testing::DemoCorpus(kSequences, kSeconds, kSeed); }

class IkeerRefineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    seq_ = harness_.CleanSequence(Corpus(), {"load", "human_fk", "retarget_targets", "ik_init"});
  }

  std::unique_ptr<curation::Stage> Make(const std::string& name,
                                        const std::vector<std::string>& overrides = {}) {
    return harness_.Make(name, overrides);
  }

  // Runs ikeer_refine on a copy of the ik_init sequence.
  Sequence Refine(const std::vector<std::string>& overrides, curation::Metrics* metrics) {
    Sequence s = seq_;
    curation::StageResult r = Make("ikeer_refine", overrides)->Process(s);
    EXPECT_EQ(r.decision, Decision::kKeep) << r.details;
    if (metrics != nullptr) *metrics = r.metrics;
    return s;
  }

  curation::Metrics Measure(Sequence seq) { return harness_.Measure(std::move(seq)); }

  testing::StageHarness harness_;
  Sequence seq_;
};

TEST_F(IkeerRefineTest, RaisesEnergyAlignmentOverIkInitAndStaysInsideTheLimits) {
  curation::Metrics own;
  const Sequence refined = Refine({}, &own);
  const curation::Metrics before = Measure(seq_);
  const curation::Metrics after = Measure(refined);
  // The independent measurement: retarget_metrics' NCC on the robot's upper-body links.
  RecordProperty("ncc_robot_before", std::to_string(before.at("ncc_robot")));
  RecordProperty("ncc_robot_after", std::to_string(after.at("ncc_robot")));
  RecordProperty("g_mpjpe_before", std::to_string(before.at("g_mpjpe_m")));
  RecordProperty("g_mpjpe_after", std::to_string(after.at("g_mpjpe_m")));
  EXPECT_GT(after.at("ncc_robot"), before.at("ncc_robot") + 0.02)
      << "before " << before.at("ncc_robot") << " after " << after.at("ncc_robot");
  EXPECT_GT(own.at("ncc_after"), own.at("ncc_before"));
  EXPECT_EQ(after.at("joint_violation_max_rad"), 0.0);
  // Tracking stays close: the refinement trades little position error for the alignment.
  EXPECT_LT(after.at("g_mpjpe_m"), 1.5 * before.at("g_mpjpe_m"));
  // Every joint inside its URDF limits, checked against the URDF figures directly.
  const RobotModel& model = harness_.resources().robot->model;
  for (int t = 0; t < refined.robot.frames(); ++t) {
    for (int j = 0; j < model.num_q(); ++j) {
      ASSERT_GE(refined.robot.q(t, j), model.joint(j).lower) << "frame " << t << " joint " << j;
      ASSERT_LE(refined.robot.q(t, j), model.joint(j).upper) << "frame " << t << " joint " << j;
    }
  }
  EXPECT_EQ(own.at("limit_violation_rad"), 0.0);
}

TEST_F(IkeerRefineTest, StitchedWindowsHaveNoJumpAtTheSeams) {
  const int T = seq_.frames();
  const int window = 70, overlap = 12;
  ASSERT_LT(window, T);
  curation::Metrics own;
  const Sequence refined =
      Refine({"window=" + std::to_string(window), "overlap=" + std::to_string(overlap)}, &own);
  const auto windows = RefineWindows(T, window, overlap);
  ASSERT_GE(windows.size(), 3u);
  EXPECT_EQ(own.at("windows"), static_cast<double>(windows.size()));
  // A seam would show as a jump: a spike of the second difference (the step's change), which
  // smooth motion keeps small. Per interior frame, the largest |x(t+1) − 2x(t) + x(t−1)| over
  // the root position and the joints.
  const RobotTrajectory& r = refined.robot;
  std::vector<double> accel(static_cast<size_t>(T), 0.0);
  for (int t = 1; t + 1 < T; ++t) {
    const double aq = (r.q.row(t + 1) - 2.0 * r.q.row(t) + r.q.row(t - 1)).cwiseAbs().maxCoeff();
    const double ap =
        (r.p_WR.row(t + 1) - 2.0 * r.p_WR.row(t) + r.p_WR.row(t - 1)).cwiseAbs().maxCoeff();
    accel[static_cast<size_t>(t)] = std::max(aq, ap);
  }
  // Seam frames: around each window's start and the previous window's end (the blended
  // overlap's two edges).
  std::vector<bool> seam(accel.size(), false);
  for (size_t k = 1; k < windows.size(); ++k) {
    for (int edge : {windows[k].first, windows[k - 1].second}) {
      for (int t = edge - 2; t <= edge + 1; ++t) {
        if (t >= 1 && t < T - 1) seam[static_cast<size_t>(t)] = true;
      }
    }
  }
  double seam_max = 0.0, elsewhere_max = 0.0;
  for (size_t t = 1; t + 1 < accel.size(); ++t) {
    double& m = seam[t] ? seam_max : elsewhere_max;
    m = std::max(m, accel[t]);
  }
  EXPECT_GT(elsewhere_max, 0.0);
  EXPECT_LE(seam_max, elsewhere_max) << "seam step " << seam_max << " elsewhere " << elsewhere_max;
}

// Loads a job with the built-in stages and losses; returns the ConfigError's text ("" if none).
std::string LoadErrors(const fs::path& job, const std::vector<std::string>& overrides = {}) {
  const curation::JobRegistries r = curation::BuiltinRegistries();
  try {
    curation::LoadJobConfig(job.string(), overrides, r.stages, r.extensions.get());
  } catch (const curation::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(IkeerRefineConfig, BadLossEntriesAreConfigErrorsNamingTheKey) {
  testing::ScratchDir dir("ikeer-refine-cfg");
  auto job = [&](const std::string& losses) {
    const fs::path path = dir / "job.yaml";
    testing::WriteTextFile(
        path, "corpus: {path: " + Corpus().string() + "}\nrobot: " +
                  (testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() +
                  "\nstages:\n  - stage: load\n  - stage: human_fk\n  - stage: retarget_targets\n  "
                  "- stage: ik_init\n"
                  "  - stage: ikeer_refine\n    params:\n      losses:\n" +
                  losses);
    return path;
  };
  EXPECT_EQ(LoadErrors(job("        - {loss: keypoints, weight: 1}\n")), "");
  const std::string unknown =
      LoadErrors(job("        - {loss: keypoints}\n        - {loss: no_such_loss, weight: 1}\n"));
  EXPECT_THAT(unknown, HasSubstr("stages[4] (ikeer_refine).params.losses[1].loss"));
  EXPECT_THAT(unknown, HasSubstr("unknown loss 'no_such_loss'"));
  EXPECT_THAT(unknown, HasSubstr("energy_envelope"));  // lists the known ones

  const std::string bad_param =
      LoadErrors(job("        - {loss: joint_limits, weight: 1, params: {bogus_knob: 3}}\n"));
  EXPECT_THAT(bad_param, HasSubstr("losses[0].params.bogus_knob"));

  const std::string bad_range =
      LoadErrors(job("        - {loss: energy_envelope, params: {min_std: -1}}\n"));
  EXPECT_THAT(bad_range, HasSubstr("losses[0].params.min_std"));

  const std::string bad_weight = LoadErrors(job("        - {loss: keypoints, weight: -2}\n"));
  EXPECT_THAT(bad_weight, HasSubstr("losses[0].weight"));
  EXPECT_THAT(bad_weight, HasSubstr(">= 0"));
  const std::string nan_weight = LoadErrors(job("        - {loss: keypoints, weight: .nan}\n"));
  EXPECT_THAT(nan_weight, HasSubstr("losses[0].weight"));
}

TEST(ShippedConfigs, EveryJobFileUnderConfigsLoads) {
  // The corpus path is replaced by a demo corpus (beat2_g1's /data does not exist here, and
  // the demo configs' ../demo_out may not have been made); nothing opens it while loading.
  const std::string corpus = "corpus.path=" + Corpus().string();
  std::vector<fs::path> jobs = {testing::SourceDir() / "configs/demo.yaml",
                                testing::SourceDir() / "configs/beat2_g1.yaml"};
  for (const auto& e : fs::directory_iterator(testing::SourceDir() / "configs/variants")) {
    if (e.path().extension() == ".yaml") jobs.push_back(e.path());
  }
  for (const char* v : {"ik_only", "gradient_only", "ikeer", "ikeer_no_ee"}) {
    EXPECT_TRUE(fs::exists(testing::SourceDir() / "configs/variants" / (std::string(v) + ".yaml")))
        << v;
  }
  for (const fs::path& job : jobs) {
    EXPECT_EQ(LoadErrors(job, {corpus}), "") << job;
  }
}

// `ikeer run` of refine jobs with the example loss plug-in; returns the mean root height.
double MeanRootHeight(const fs::path& out) {
  const testing::SampleSet samples = testing::ReadAllSamples(out);
  EXPECT_FALSE(samples.empty()) << out;
  double sum = 0.0;
  long n = 0;
  for (const auto& [key, members] : samples) {
    const io::NpyArray a = io::ParseNpy(members.at("root_pos.npy"), key + ":root_pos.npy");
    const std::vector<double> v = a.ToDoubles();
    for (size_t i = 2; i < v.size(); i += 3) {
      sum += v[i];
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : NAN;
}

TEST(ExampleLossPlugin, PullsThePelvisAndBadPluginsAreClearErrors) {
  testing::ScratchDir dir("ikeer-refine-plugin");
  auto job = [&](const std::string& name, const std::string& plugins,
                 const std::string& extra_loss) {
    const fs::path path = dir / (name + ".yaml");
    testing::WriteTextFile(
        path,
        "corpus: {path: " + Corpus().string() + ", ids: [" +
            testing::StageHarness::CleanSequenceId(Corpus()) + "]}\nrobot: " +
            (testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() +
            "\nplugins: [" + plugins +
            "]\nstages:\n  - stage: load\n  - stage: human_fk\n  - stage: retarget_targets\n  - "
            "stage: ik_init\n"
            "  - stage: ikeer_refine\n    params:\n      iterations: 5\n      outer_iterations: 1\n"
            "      losses:\n        - {loss: keypoints, weight: 1}\n" +
            extra_loss + "output: {write_audio: false, reports: false}\nrun: {progress: none}\n");
    return path;
  };
  const std::string plugin = IKEER_EXAMPLE_LOSS_PLUGIN;
  const fs::path base = job("base", plugin, "");
  const fs::path pulled =
      job("pulled", plugin, "        - {loss: pelvis_height, weight: 1000, params: {z_m: 0.45}}\n");
  const auto run = [&](const fs::path& j, const std::string& out) {
    return testing::RunIkeer("run " + j.string() + " --threads 1 --out " + (dir / out).string());
  };
  testing::CommandResult a = run(base, "base");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  testing::CommandResult b = run(pulled, "pulled");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const double z_base = MeanRootHeight(dir / "base");
  const double z_pulled = MeanRootHeight(dir / "pulled");
  // Without it the pelvis follows the human (~0.7-0.8 m); a weight of 1000 against keypoint
  // tracking pulls it most of the way to 0.45 m.
  EXPECT_GT(z_base, 0.6);
  EXPECT_LT(z_pulled, z_base - 0.1) << "base " << z_base << " pulled " << z_pulled;

  // The loss is unknown without the plug-in.
  testing::CommandResult missing_loss =
      run(job("noplug", "", "        - {loss: pelvis_height}\n"), "noplug");
  EXPECT_EQ(missing_loss.exit_code, 2);
  EXPECT_THAT(missing_loss.output, HasSubstr("unknown loss 'pelvis_height'"));
  testing::CommandResult bad_path =
      run(job("badpath", "nope/libmissing_loss.so", "        - {loss: pelvis_height}\n"), "bp");
  EXPECT_EQ(bad_path.exit_code, 2);
  EXPECT_THAT(bad_path.output, HasSubstr("libmissing_loss.so: file not found"));
  testing::CommandResult no_entry =
      run(job("noentry", IKEER_TEST_NO_ENTRY_PLUGIN, "        - {loss: pelvis_height}\n"), "ne");
  EXPECT_EQ(no_entry.exit_code, 2);
  EXPECT_THAT(no_entry.output, HasSubstr("no entry point 'ikeer_plugin_register'"));
  EXPECT_FALSE(fs::exists(dir / "bp"));
  EXPECT_FALSE(fs::exists(dir / "ne"));
}

}  // namespace
}  // namespace ikeer::retarget
