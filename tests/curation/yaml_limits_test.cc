// YAML documents that expand to enormous trees through anchors and aliases ("billion laughs")
// or nest absurdly deep: every reader of user YAML — job files (and --set values), robot
// descriptions, keypoint maps, capsule files — must refuse them quickly with bounded memory
// (io/yaml_limits.h), under a memory cap and a watchdog (tests/common/memory_cap.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/memory_cap.h"
#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/job_config.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int64_t kCap = int64_t{512} << 20;
constexpr int kTimeoutS = 30;

// Nine levels of ten aliases: 10^9 leaves in ~600 bytes. Anchors a0..a8 as top-level keys
// `prefix`a0... (so a job file can hold them under one unknown key or at the top).
std::string Bomb(const std::string& indent = "") {
  std::string y = indent + "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 8; ++level) {
    const std::string prev = "*a" + std::to_string(level - 1);
    y += indent + "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) y += (i ? ", " : "") + prev;
    y += "]\n";
  }
  return y;
}

CappedResult LoadJob(const fs::path& job, const std::vector<std::string>& overrides = {}) {
  return RunUnderMemoryCap(
      [&] {
        const curation::JobRegistries registries = curation::BuiltinRegistries();
        (void)curation::LoadJobConfig(job.string(), overrides, registries.stages,
                                      registries.extensions.get())
            .Hash();
        return std::string("loaded");
      },
      kCap, kTimeoutS);
}

void ExpectRefusedAsBomb(const CappedResult& r, const std::string& file) {
  EXPECT_EQ(r.outcome, CappedResult::kError) << Describe(r);
  EXPECT_THAT(r.message, HasSubstr(file)) << Describe(r);
  EXPECT_THAT(r.message, HasSubstr("YAML nodes")) << Describe(r);
  EXPECT_LT(r.rss_growth, int64_t{128} << 20) << Describe(r);
}

const char kJobHead[] =
    "name: bomb\n"
    "corpus: {format: beat2, path: /nonexistent}\n";

TEST(YamlLimits, JobFileBombIsRefusedWherevertheAliasesAreUsed) {
  ScratchDir dir("yaml-bomb");
  // The anchors alone (under an unknown key), then the bomb where a walk or an emit would
  // expand it: a string list, and a MapList parameter (stored as flow YAML text).
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unknown_key", std::string(kJobHead) + "stages: [load]\nlol:\n" + Bomb("  ")},
      {"string_list",
       Bomb() + kJobHead + "stages:\n  - stage: load\n" + "corpus2: {splits: *a8}\n"},
      {"maplist_param", Bomb() + kJobHead +
                            "stages:\n  - stage: load\n  - stage: human_fk\n  - stage: ik_init\n"
                            "  - stage: ikeer_refine\n    params:\n      losses:\n"
                            "        - {loss: keypoints, weight: 1.0, params: {x: *a8}}\n"},
  };
  for (const auto& [name, text] : cases) {
    SCOPED_TRACE(name);
    const fs::path job = dir / (name + ".yaml");
    WriteTextFile(job, text);
    ExpectRefusedAsBomb(LoadJob(job), job.string());
  }
}

TEST(YamlLimits, BombInASetValueIsRefused) {
  ScratchDir dir("yaml-bomb-set");
  const fs::path job = dir / "job.yaml";
  WriteTextFile(job, std::string(kJobHead) + "stages: [load]\n");
  std::string value = "{b0: &b0 [x, x, x, x, x, x, x, x, x, x]";
  for (int level = 1; level <= 8; ++level) {
    value += ", b" + std::to_string(level) + ": &b" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) value += (i ? ", " : "") + ("*b" + std::to_string(level - 1));
    value += "]";
  }
  value += "}";
  CappedResult r = LoadJob(job, {"stages[0].params=" + value});
  ExpectRefusedAsBomb(r, job.string());
  EXPECT_THAT(r.message, HasSubstr("--set")) << Describe(r);
}

TEST(YamlLimits, DeeplyNestedJobFileIsAnErrorNotAStackOverflow) {
  ScratchDir dir("yaml-deep");
  const fs::path job = dir / "job.yaml";
  WriteTextFile(job, std::string(kJobHead) + "stages: [load]\nx: " + std::string(100000, '[') +
                         std::string(100000, ']') + "\n");
  CappedResult r = LoadJob(job);
  EXPECT_EQ(r.outcome, CappedResult::kError) << Describe(r);
  EXPECT_THAT(r.message, HasSubstr(job.string())) << Describe(r);
}

TEST(YamlLimits, RobotDescriptionAndKeypointMapBombsAreRefused) {
  ScratchDir dir("yaml-bomb-robot");
  const fs::path robot = dir / "robot.yaml";
  WriteTextFile(robot, Bomb() + "name: r\nurdf: r.urdf\nroot_link: base\njoints: *a8\n");
  CappedResult r = RunUnderMemoryCap(
      [&] {
        (void)retarget::LoadRobotDescription(robot);
        return std::string("loaded");
      },
      kCap, kTimeoutS);
  ExpectRefusedAsBomb(r, robot.string());

  const fs::path map = dir / "map.yaml";
  WriteTextFile(map, Bomb() + "robot: unitree_g1_29dof\nstages: *a8\n");
  const fs::path g1 = SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml";
  CappedResult m = RunUnderMemoryCap(
      [&] {
        const retarget::RobotDescription desc = retarget::LoadRobotDescription(g1);
        (void)retarget::KeypointMap::Load(map, desc);
        return std::string("loaded");
      },
      kCap, kTimeoutS);
  ExpectRefusedAsBomb(m, map.string());
}

TEST(YamlLimits, TheShippedFilesAreFarBelowTheLimit) {
  // The limit must never bite a real file: the shipped job and descriptions load.
  CappedResult r = RunUnderMemoryCap(
      [&] {
        const fs::path g1 = SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml";
        const retarget::RobotDescription desc = retarget::LoadRobotDescription(g1);
        (void)retarget::KeypointMap::Load(SourceDir() / "configs/keypoint_maps/g1_smplx.yaml",
                                          desc);
        return std::string("loaded");
      },
      kCap, kTimeoutS);
  EXPECT_EQ(r.outcome, CappedResult::kReturned) << Describe(r);
}

}  // namespace
}  // namespace ikeer::testing
