// `ikeer bench`, run as a user runs it (the executable), on a tiny corpus: every figure of the
// JSON present, positive and finite, per size where the issue says so; the KDL peer's solutions
// on their targets; the temporary work folder gone afterwards. No timing is asserted.
//
// Oracles: frame counts derived by hand (sequences x seconds x 30 fps); the machine's CPU count
// and model from `nproc` and /proc/cpuinfo read by the shell; the version from `ikeer --version`;
// properties of rates (an all-sizes rate, total frames / total seconds, lies between the
// per-size rates; scaling = 2-thread rate / 1-thread rate); LMA's own convergence bound (it
// stops when the pose error, weighted 1 per metre and 0.01 per radian, is below 1e-5: converged
// solves are within 10 µm and 1 mrad).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "common/test_util.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using ::ikeer::testing::IkeerBinary;
using ::ikeer::testing::ReadTextFile;
using ::ikeer::testing::RunCommand;
using ::ikeer::testing::ScratchDir;
using ::ikeer::testing::SourceDir;
using ::testing::HasSubstr;
using json = nlohmann::json;

// The smallest bench: sizes 1 and 2, 6 s sequences (make-demo-corpus's minimum length).
constexpr int kFps = 30;
constexpr int kSeconds = 6;

const std::vector<std::string> kRateKeys = {"ik_init_fps_per_core", "refine_fps_per_core",
                                            "pipeline_fps_per_core", "pipeline_fps_2_threads",
                                            "kdl_ik_fps_per_core"};

std::string Bench(const std::string& args) {
  return IkeerBinary().string() + " bench --job " + (SourceDir() / "configs/demo.yaml").string() +
         " " + args + " 2>&1";
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

bool PositiveFinite(const json& v) {
  return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() > 0.0;
}

// The checks of one small bench run (each a function so the one expensive run — ctest runs
// every TEST in its own process — serves them all).
void CheckEveryFigure(const json& j, const std::string& output) {
  for (const std::string& key : kRateKeys) {
    EXPECT_TRUE(j.contains(key) && PositiveFinite(j[key])) << key << ": " << j.value(key, json());
  }
  ASSERT_TRUE(j.contains("peak_rss_mb") && j["peak_rss_mb"].is_object());
  ASSERT_TRUE(j.contains("per_size") && j["per_size"].is_object());
  for (const std::string size : {"1", "2"}) {
    EXPECT_TRUE(j["peak_rss_mb"].contains(size) && PositiveFinite(j["peak_rss_mb"][size])) << size;
    ASSERT_TRUE(j["per_size"].contains(size)) << size;
    const json& s = j["per_size"][size];
    for (const std::string& key : kRateKeys) {
      EXPECT_TRUE(s.contains(key) && PositiveFinite(s[key])) << size << "." << key;
    }
    EXPECT_TRUE(PositiveFinite(s["peak_rss_mb"])) << size;
    // Every sequence went through both timed stages.
    EXPECT_EQ(s["ik_init_sequences"], std::stoi(size));
    EXPECT_EQ(s["refine_sequences"], std::stoi(size));
    EXPECT_EQ(s["stage_failures"], 0);
    EXPECT_EQ(s["pipeline_failed_runs"], 0);
  }
  EXPECT_EQ(j["peak_rss_mb"].size(), 2u);
  // Deterministic keys only: no date or time anywhere.
  EXPECT_FALSE(j.contains("date"));
  EXPECT_FALSE(j.contains("time"));
  EXPECT_THAT(output, HasSubstr("ik_init frames/s per core"));
  EXPECT_THAT(output, HasSubstr("KDL LMA frames/s per core"));
}

void CheckFramesAndRates(const json& j) {
  EXPECT_EQ(j["per_size"]["1"]["frames"], 1 * kSeconds * kFps);
  EXPECT_EQ(j["per_size"]["2"]["frames"], 2 * kSeconds * kFps);
  EXPECT_EQ(j["frames"], 3 * kSeconds * kFps);
  EXPECT_EQ(j["corpus"]["sizes"], json::array({1, 2}));
  for (const std::string& key : kRateKeys) {
    const double a = j["per_size"]["1"][key], b = j["per_size"]["2"][key], all = j[key];
    EXPECT_GE(all, std::min(a, b) * (1 - 1e-9)) << key;
    EXPECT_LE(all, std::max(a, b) * (1 + 1e-9)) << key;
  }
  for (const json& s : {j, j["per_size"]["1"], j["per_size"]["2"]}) {
    EXPECT_NEAR(
        s["pipeline_scaling_2_threads"].get<double>(),
        s["pipeline_fps_2_threads"].get<double>() / s["pipeline_fps_per_core"].get<double>(), 1e-9);
    EXPECT_NEAR(s["ik_init_over_kdl_fps_ratio"].get<double>(),
                s["ik_init_fps_per_core"].get<double>() / s["kdl_ik_fps_per_core"].get<double>(),
                1e-9);
    // Costs in FK + Jacobian units: CPU seconds per frame over the unit's CPU seconds, so the
    // ratio of two stages' costs is the inverse ratio of their CPU-time rates.
    const json& c = s["cost_per_frame_units"];
    EXPECT_TRUE(PositiveFinite(s["cost_unit_us"])) << s.dump();
    for (const char* k : {"ik_init", "ikeer_refine", "pipeline_1_thread", "kdl_lma_4_limbs"}) {
      EXPECT_TRUE(PositiveFinite(c[k])) << k;
    }
    EXPECT_NEAR(
        c["ikeer_refine"].get<double>() / c["ik_init"].get<double>(),
        s["ik_init_fps_per_core_cpu"].get<double>() / s["refine_fps_per_core_cpu"].get<double>(),
        1e-6);
    EXPECT_NEAR(c["ik_init"].get<double>(),
                1e6 / s["ik_init_fps_per_core_cpu"].get<double>() / s["cost_unit_us"].get<double>(),
                1e-6 * c["ik_init"].get<double>());
    // One frame of IK is several FK + Jacobian evaluations (iterations), never fewer than one.
    EXPECT_GT(c["ik_init"].get<double>(), 1.0);
    EXPECT_GT(s["cost_unit_keypoints"].get<int>(), 0);
  }
}

void CheckKdlReachesItsTargets(const json& j) {
  // Four limbs: legs from the pelvis, arms from the torso, 6 and 7 joints on the G1.
  ASSERT_EQ(j["kdl_limbs"].size(), 4u);
  for (const json& limb : j["kdl_limbs"]) {
    const std::string tip = limb["tip_link"];
    const bool leg = tip.find("ankle") != std::string::npos;
    EXPECT_EQ(limb["base_link"], leg ? "pelvis" : "torso_link") << tip;
    EXPECT_EQ(limb["joints"], leg ? 6 : 7) << tip;
  }
  // The scaled targets are within the limbs' reach, so LMA converges almost everywhere, and a
  // converged solve is within 10 µm and 1 mrad (its stopping rule); a wrongly built chain
  // (axis, joint origin, base pose) would put the tip centimetres off.
  EXPECT_LT(j["kdl_failure_frac"].get<double>(), 0.05);
  EXPECT_LT(j["kdl_pos_err_mean_m"].get<double>(), 1e-3);
  EXPECT_LT(j["kdl_rot_err_mean_rad"].get<double>(), 5e-3);
  // ik_init trades the limbs off against the whole body: millimetres, not zero, and never
  // decimetres on this clean corpus.
  EXPECT_TRUE(PositiveFinite(j["ik_init_limb_pos_err_mean_m"]));
  EXPECT_LT(j["ik_init_limb_pos_err_mean_m"].get<double>(), 0.05);
}

void CheckMachineAndVersion(const json& j) {
  const testing::CommandResult nproc = RunCommand("nproc");
  ASSERT_EQ(nproc.exit_code, 0);
  EXPECT_EQ(j["machine"]["nproc"], std::stoi(nproc.output));
  const testing::CommandResult model =
      RunCommand("grep -m1 '^model name' /proc/cpuinfo | sed 's/^[^:]*: *//'");
  EXPECT_EQ(j["machine"]["cpu_model"], Trim(model.output));
  const testing::CommandResult version = RunCommand(IkeerBinary().string() + " --version");
  EXPECT_THAT(version.output, HasSubstr(j["ikeer_version"].get<std::string>()));
  // The pipeline is the shipped main job's own stage list, read from the file.
  const std::string demo = ReadTextFile(SourceDir() / "configs/demo.yaml");
  for (const json& stage : j["job"]["stages"]) {
    EXPECT_THAT(demo, HasSubstr("stage: " + stage.get<std::string>()));
  }
}

TEST(BenchTest, SmallBenchWritesEveryFigure) {
  const ScratchDir scratch("bench_test");
  const fs::path json_file = scratch / "bench.json";
  const testing::CommandResult r = RunCommand(
      Bench("--sizes 1,2 --seconds " + std::to_string(kSeconds) + " --json " + json_file.string()));
  std::cout << r.output;  // the table, for whoever reads the test log (no timing asserted)
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(json_file)) << r.output;
  const json j = json::parse(ReadTextFile(json_file));
  ASSERT_TRUE(j.is_object());
  {
    SCOPED_TRACE("every figure");
    CheckEveryFigure(j, r.output);
  }
  {
    SCOPED_TRACE("frames and rates");
    CheckFramesAndRates(j);
  }
  {
    SCOPED_TRACE("KDL");
    CheckKdlReachesItsTargets(j);
  }
  {
    SCOPED_TRACE("machine");
    CheckMachineAndVersion(j);
  }
  // The temporary work folder (no --work) is gone.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("work folder (\\S+) \\(temporary\\)")))
      << r.output;
  EXPECT_FALSE(fs::exists(m[1].str())) << m[1].str();
}

TEST(BenchArgsTest, BadArgumentsStopBeforeAnyWork) {
  for (const std::string args : {"--sizes 0", "--sizes 2,2", "--sizes 3,x", "--seconds 2"}) {
    const testing::CommandResult r = RunCommand(Bench(args));
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(args.substr(0, args.find(' ')))) << args;
  }
  const testing::CommandResult r =
      RunCommand(IkeerBinary().string() + " bench --job /nonexistent/job.yaml 2>&1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/job.yaml"));
}

}  // namespace
}  // namespace ikeer
