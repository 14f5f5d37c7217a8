// A key given twice in one mapping of a user's YAML file (io/yaml_repeated_keys.h): yaml-cpp
// keeps both entries, so every reader must refuse the file naming the file, the key's path and
// the lines. The finder itself on hand-written documents (paths and lines counted by hand, the
// same key in sibling mappings allowed), then each reader: job file, robot.yaml, collision
// capsules, keypoint map, skeleton map — each a copy of a shipped file with one key repeated,
// which loads without the repetition.
#include "io/yaml_repeated_keys.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/job_config.h"
#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"
#include "retarget/skeleton_map.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(FindRepeatedYamlKey, NamesThePathAndBothLines) {
  // Line numbers by hand: the second `weight` is on line 6, the first on line 5.
  const YAML::Node doc = YAML::Load(
      "name: x\n"                    // 1
      "stages:\n"                    // 2
      "  - stage: load\n"            // 3
      "  - stage: refine\n"          // 4
      "    params: {weight: 1,\n"    // 5
      "             weight: 2}\n");  // 6
  const auto r = io::FindRepeatedYamlKey(doc);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->path, "stages[1].params.weight");
  EXPECT_EQ(r->line, 6);
  EXPECT_EQ(r->first_line, 5);
  EXPECT_EQ(io::RepeatedKeyProblem(*r),
            "given twice (line 6; first on line 5); a key may appear once in a mapping");
  EXPECT_EQ(io::RepeatedKeyProblem(*r, false),
            "given twice (first on line 5); a key may appear once in a mapping");

  const auto top = io::FindRepeatedYamlKey(YAML::Load("a: 1\nb: 2\na: 3\n"));
  ASSERT_TRUE(top.has_value());
  EXPECT_EQ(top->path, "a");
  EXPECT_EQ(top->line, 3);
  EXPECT_EQ(top->first_line, 1);
}

TEST(FindRepeatedYamlKey, AcceptsUniqueKeysSiblingsAndDeepNesting) {
  EXPECT_FALSE(io::FindRepeatedYamlKey(YAML::Load("a: {x: 1}\nb: {x: 2}\nc: [{x: 1}, {x: 2}]\n")));
  EXPECT_FALSE(io::FindRepeatedYamlKey(YAML::Load("[]")));
  EXPECT_FALSE(io::FindRepeatedYamlKey(YAML::Node()));
  // Equal values under different keys, and keys that differ only in case, are not repeats.
  EXPECT_FALSE(io::FindRepeatedYamlKey(YAML::Load("a: 1\nA: 1\nb: 1\n")));
  // A repeat at the bottom of a nested document is found, with its whole path.
  const int depth = 100;  // (yaml-cpp refuses much deeper documents itself)
  const std::string deep = std::string(depth, '[') + "{k: 1, k: 2}" + std::string(depth, ']');
  const auto r = io::FindRepeatedYamlKey(YAML::Load(deep));
  ASSERT_TRUE(r.has_value());
  std::string path;
  for (int i = 0; i < depth; ++i) path += "[0]";
  EXPECT_EQ(r->path, path + ".k");
  EXPECT_EQ(r->line, 1);
}

// Copies `src` to `dst` with `line` inserted after the first line starting with `after`.
void CopyWithLineAfter(const fs::path& src, const fs::path& dst, const std::string& after,
                       const std::string& line) {
  const std::string text = ReadTextFile(src);
  const size_t at = text.find("\n" + after);
  ASSERT_NE(at, std::string::npos) << src << " has no line starting with " << after;
  const size_t end = text.find('\n', at + 1);
  WriteTextFile(dst, text.substr(0, end + 1) + line + "\n" + text.substr(end + 1));
}

// What loading says (the loaded case reads as such in a failure message).
std::string ErrorOf(const std::function<void()>& load) {
  return ikeer::testing::ErrorOf(load, "(loaded)");
}

TEST(RepeatedYamlKeys, EveryDescriptionReaderRefusesTheFile) {
  ScratchDir dir("yaml-repeated");
  const fs::path g1 = SourceDir() / "configs/robots/unitree_g1_29dof";
  const fs::path robot_dir = dir / "g1";
  fs::create_directories(robot_dir);
  for (const char* f : {"robot.yaml", "collision.yaml", "g1_29dof.urdf"}) {
    fs::copy_file(g1 / f, robot_dir / f);
  }
  const retarget::RobotDescription desc = retarget::LoadRobotDescription(robot_dir / "robot.yaml");

  // robot.yaml: a second `collision:` right after the first (line 10 of the shipped file).
  const fs::path robot = dir / "g1" / "robot_twice.yaml";
  CopyWithLineAfter(g1 / "robot.yaml", robot, "collision:", "collision: none.yaml");
  const std::string robot_error = ErrorOf([&] { (void)retarget::LoadRobotDescription(robot); });
  EXPECT_THAT(robot_error, HasSubstr("robot description " + robot.string() +
                                     ": collision: given twice (line 11; first on line 10)"));

  // The capsules file: the pelvis's capsules given a second time (line 27; the first on 25).
  const fs::path capsules = dir / "collision_twice.yaml";
  CopyWithLineAfter(g1 / "collision.yaml", capsules, "    - {a: [0.0, -0.064, -0.076]",
                    "  pelvis:\n    - {a: [0, 0, 0], b: [0, 0, 0.1], radius: 0.05}");
  const std::string capsule_error =
      ErrorOf([&] { (void)retarget::CollisionModel::Load(capsules, desc.model); });
  EXPECT_THAT(capsule_error,
              HasSubstr(capsules.string() + ": capsules.pelvis: given twice (line 27; first on "
                                            "line 25)"));

  // The keypoint map: its `robot:` key repeated.
  const fs::path map = dir / "map_twice.yaml";
  CopyWithLineAfter(SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", map,
                    "robot:", "robot: unitree_h1");
  const std::string map_error = ErrorOf([&] { (void)retarget::KeypointMap::Load(map, desc); });
  EXPECT_THAT(map_error, HasSubstr(map.string() + ": robot: given twice (line"));

  // The skeleton map: a second `pelvis:` under joints.
  const fs::path skeleton = dir / "cmu_twice.yaml";
  CopyWithLineAfter(SourceDir() / "configs/skeleton_maps/cmu.yaml", skeleton,
                    "  pelvis:", "  pelvis: LowerBack");
  const std::string skeleton_error = ErrorOf([&] { (void)retarget::SkeletonMap::Load(skeleton); });
  EXPECT_THAT(skeleton_error, HasSubstr(skeleton.string() + ": joints.pelvis: given twice (line"));

  // Without the repetition each copy loads (the error is the repetition, nothing else).
  EXPECT_NO_THROW(retarget::LoadRobotDescription(robot_dir / "robot.yaml"));
  EXPECT_NO_THROW(retarget::CollisionModel::Load(robot_dir / "collision.yaml", desc.model));
}

TEST(RepeatedYamlKeys, JobFileIsAConfigErrorAtTheSecondLine) {
  ScratchDir dir("yaml-repeated-job");
  const fs::path job = dir / "job.yaml";
  WriteTextFile(job,
                "name: a\n"                                 // 1
                "corpus: {format: beat2, path: corpus}\n"   // 2
                "stages: [load]\n"                          // 3
                "output: {dir: out, shard_max_mb: 1}\n"     // 4
                "corpus: {format: beat2, path: other}\n");  // 5
  const curation::JobRegistries registries = curation::BuiltinRegistries();
  try {
    (void)curation::LoadJobConfig(job.string(), {}, registries.stages, registries.extensions.get());
    FAIL() << "a job file with `corpus:` twice was accepted";
  } catch (const curation::ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].ToString(),
              job.string() +
                  ":5: corpus: given twice (first on line 2); a key may appear once in a mapping");
  }
}

}  // namespace
}  // namespace ikeer::testing
