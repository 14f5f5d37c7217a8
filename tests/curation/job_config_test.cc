// Job-file validation, key by key: every kind of mistake is reported before any work, with the
// file, the line and the key, and --set overrides are validated like the file.
#include "curation/job_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "common/test_util.h"
#include "curation/core/diagnostics.h"

namespace ikeer::curation {
namespace {

using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;

class NoopStage : public Stage {
 public:
  StageResult Process(Sequence&) override { return StageResult::Keep(); }
};

StageRegistry TestRegistry() {
  StageRegistry r;
  auto make = [](const Params&, const JobResources&) { return std::make_unique<NoopStage>(); };
  r.Register({"load", "test", ParamDecls().Int("n_fft", 1024, 64, 16384, "fft"), make});
  r.Register({"filter", "test",
              ParamDecls()
                  .Double("max_float_s", 1.0, 0.0, 60.0, "longest float")
                  .Bool("strict", false, "strict mode")
                  .String("mode", "drop", "policy", {"drop", "trim"})
                  .DoubleList("offset", {0, 0, 0}, "offset", 3),
              make});
  r.Register(
      {"solve", "test", ParamDecls().Int("iterations", 10, 1, 100, "iters"), make, {"load"}});
  return r;
}

struct Fixture {
  ScratchDir dir{"jobcfg"};
  std::string Write(const std::string& text) {
    const auto path = dir / "job.yaml";
    WriteTextFile(path, text);
    std::filesystem::create_directories(dir / "corpus");
    return path.string();
  }
};

const char* kGood = R"(name: t
corpus:
  path: corpus
  splits: [train, test]
stages:
  - stage: load
  - stage: filter
    params:
      max_float_s: 2.5
      mode: trim
  - stage: solve
output:
  dir: out
)";

// Loads and returns the diagnostics of the ConfigError (fails the test if none is thrown).
std::vector<Diagnostic> Errors(const std::string& file, std::vector<std::string> overrides = {}) {
  StageRegistry reg = TestRegistry();
  try {
    LoadJobConfig(file, overrides, reg);
  } catch (const ConfigError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return {};
}

TEST(JobConfig, GoodFileResolvesPathsParamsAndOrder) {
  Fixture f;
  const std::string file = f.Write(kGood);
  StageRegistry reg = TestRegistry();
  JobConfig job = LoadJobConfig(file, {}, reg);
  EXPECT_EQ(job.name, "t");
  EXPECT_EQ(job.corpus.path, (f.dir.path() / "corpus").string());
  EXPECT_EQ(job.output.dir, (f.dir.path() / "out").string());
  ASSERT_EQ(job.stages.size(), 3u);
  EXPECT_EQ(job.stages[0].id, "load");
  EXPECT_EQ(job.stages[1].params.GetDouble("max_float_s"), 2.5);
  EXPECT_TRUE(job.stages[1].params.IsSet("max_float_s"));
  EXPECT_FALSE(job.stages[1].params.GetBool("strict"));  // default filled in
  EXPECT_EQ(job.stages[1].params.GetString("mode"), "trim");
  EXPECT_EQ(job.stages[2].needs, std::vector<std::string>{"load"});  // the stage's default need
  EXPECT_EQ(job.stages[1].needs, std::vector<std::string>{"load"});  // the one written before
}

TEST(JobConfig, HashIgnoresThreadsAndOutputDirButNotParams) {
  Fixture f;
  const std::string file = f.Write(kGood);
  StageRegistry reg = TestRegistry();
  const std::string h0 = LoadJobConfig(file, {}, reg).Hash();
  EXPECT_EQ(h0, LoadJobConfig(file, {"run.threads=7", "output.dir=/tmp/x"}, reg).Hash());
  EXPECT_NE(h0, LoadJobConfig(file, {"stages.filter.params.max_float_s=3"}, reg).Hash());
}

TEST(JobConfig, UnknownTopLevelKeyNamesFileLineAndKey) {
  Fixture f;
  const std::string file = f.Write(std::string(kGood) + "ouptut:\n  dir: x\n");
  auto errors = Errors(file);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].file, file);
  EXPECT_EQ(errors[0].line, 14);
  EXPECT_EQ(errors[0].key, "ouptut");
  EXPECT_THAT(errors[0].message, HasSubstr("unknown key"));
  EXPECT_THAT(errors[0].ToString(), HasSubstr("job.yaml:14: ouptut: unknown key"));
}

TEST(JobConfig, UnknownStageIsReportedWithTheKnownOnes) {
  Fixture f;
  auto errors = Errors(f.Write("corpus: {path: corpus}\nstages:\n  - stage: lod\n"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].line, 3);
  EXPECT_EQ(errors[0].key, "stages[0] (lod).stage");
  EXPECT_THAT(errors[0].message, HasSubstr("unknown stage 'lod'"));
  EXPECT_THAT(errors[0].message, HasSubstr("load"));
}

TEST(JobConfig, UnknownParameterListsTheDeclaredOnes) {
  Fixture f;
  auto errors = Errors(f.Write(
      "corpus: {path: corpus}\nstages:\n  - stage: filter\n    params:\n      max_flot_s: 1\n"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].line, 5);
  EXPECT_EQ(errors[0].key, "stages[0] (filter).params.max_flot_s");
  EXPECT_THAT(errors[0].message, HasSubstr("max_float_s"));
}

TEST(JobConfig, WrongTypesAreReportedPerKey) {
  Fixture f;
  auto errors = Errors(f.Write(R"(corpus: {path: corpus}
stages:
  - stage: filter
    params:
      max_float_s: soon
      strict: maybe
      offset: [1, 2]
  - stage: solve
    params: {iterations: 2.5}
)"));
  ASSERT_EQ(errors.size(), 4u);
  EXPECT_EQ(errors[0].key, "stages[0] (filter).params.max_float_s");
  EXPECT_EQ(errors[0].line, 5);
  EXPECT_THAT(errors[0].message, HasSubstr("expected double"));
  EXPECT_EQ(errors[1].key, "stages[0] (filter).params.strict");
  EXPECT_THAT(errors[1].message, HasSubstr("expected bool"));
  EXPECT_EQ(errors[2].key, "stages[0] (filter).params.offset");
  EXPECT_THAT(errors[2].message, HasSubstr("expected 3 numbers"));
  EXPECT_EQ(errors[3].key, "stages[1] (solve).params.iterations");
  EXPECT_THAT(errors[3].message, HasSubstr("expected int"));
}

TEST(JobConfig, OutOfRangeAndBadChoice) {
  Fixture f;
  auto errors = Errors(f.Write(R"(corpus: {path: corpus, limit: -1}
stages:
  - stage: filter
    params: {max_float_s: 61, mode: keep}
)"));
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0].key, "corpus.limit");
  EXPECT_THAT(errors[0].message, HasSubstr("below the minimum 0"));
  EXPECT_EQ(errors[1].key, "stages[0] (filter).params.max_float_s");
  EXPECT_THAT(errors[1].message, HasSubstr("above the maximum 60"));
  EXPECT_EQ(errors[2].key, "stages[0] (filter).params.mode");
  EXPECT_THAT(errors[2].message, HasSubstr("not one of {drop, trim}"));
}

TEST(JobConfig, MissingNeedAndCycleAndDuplicateId) {
  Fixture f;
  auto missing = Errors(f.Write("corpus: {path: corpus}\nstages:\n  - stage: solve\n"));
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].key, "stages");
  EXPECT_THAT(missing[0].message, HasSubstr("'solve' needs 'load', which is not in this job"));

  auto cycle = Errors(f.Write(R"(corpus: {path: corpus}
stages:
  - {stage: load, needs: [b]}
  - {stage: filter, id: a, needs: [load]}
  - {stage: filter, id: b, needs: [a]}
)"));
  ASSERT_EQ(cycle.size(), 1u);
  EXPECT_THAT(cycle[0].message, HasSubstr("cycle"));
  EXPECT_THAT(cycle[0].message, HasSubstr("load"));
  EXPECT_THAT(cycle[0].message, HasSubstr("a"));

  auto dup = Errors(f.Write("corpus: {path: corpus}\nstages: [load, load]\n"));
  ASSERT_EQ(dup.size(), 1u);
  EXPECT_THAT(dup[0].message, HasSubstr("duplicate stage id 'load'"));
}

TEST(JobConfig, NeedsReorderStablyFromWhatIsWritten) {
  Fixture f;
  const std::string file = f.Write(R"(corpus: {path: corpus}
stages:
  - {stage: solve, needs: [load]}
  - {stage: filter, needs: []}
  - {stage: load, needs: [filter]}
)");
  StageRegistry reg = TestRegistry();
  JobConfig job = LoadJobConfig(file, {}, reg);
  ASSERT_EQ(job.stages.size(), 3u);
  EXPECT_EQ(job.stages[0].id, "filter");
  EXPECT_EQ(job.stages[1].id, "load");
  EXPECT_EQ(job.stages[2].id, "solve");
}

TEST(JobConfig, CorpusAndSectionsAreChecked) {
  Fixture f;
  auto errors = Errors(f.Write(R"(corpus: {splits: [train, dev]}
stages: [load]
output: {shard_max_mb: 0, zip: true}
run: {progress: fancy}
robot: missing/robot.yaml
)"));
  std::vector<std::string> keys;
  for (const auto& e : errors) keys.push_back(e.key);
  EXPECT_THAT(keys,
              ::testing::UnorderedElementsAre("corpus.path", "corpus.splits", "robot",
                                              "output.shard_max_mb", "output.zip", "run.progress"));
}

// Found by the job_config fuzz target (an empty file; tests/fuzz/regressions/job_config/): a
// job without `corpus:` escaped as yaml-cpp's InvalidNode instead of naming the key.
TEST(JobConfig, MissingCorpusIsAConfigError) {
  Fixture f;
  for (const char* text : {"", "stages: [load]\n", "corpus: 3\nstages: [load]\n"}) {
    auto errors = Errors(f.Write(text));
    std::vector<std::string> keys;
    for (const auto& e : errors) keys.push_back(e.key);
    EXPECT_THAT(keys, ::testing::Contains("corpus")) << "'" << text << "'";
  }
}

TEST(JobConfig, SetOverridesApplyAndAreValidatedLikeTheFile) {
  Fixture f;
  const std::string file = f.Write(kGood);
  StageRegistry reg = TestRegistry();
  JobConfig job = LoadJobConfig(
      file, {"stages.filter.params.max_float_s=4", "corpus.limit=3", "corpus.splits=[val]"}, reg);
  EXPECT_EQ(job.stages[1].params.GetDouble("max_float_s"), 4.0);
  EXPECT_EQ(job.corpus.limit, 3);
  EXPECT_EQ(job.corpus.splits, std::vector<std::string>{"val"});

  auto errors = Errors(file, {"stages.filter.params.max_float_s=100"});
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key, "stages[1] (filter).params.max_float_s");
  EXPECT_EQ(errors[0].line, 0);  // from the command line, not a line of the file
  EXPECT_THAT(errors[0].message, HasSubstr("above the maximum"));

  auto bad_target = Errors(file, {"stages.nosuch.params.x=1"});
  ASSERT_EQ(bad_target.size(), 1u);
  EXPECT_THAT(bad_target[0].key, HasSubstr("--set stages.nosuch.params.x=1"));
  EXPECT_THAT(bad_target[0].message, HasSubstr("no element 'nosuch'"));

  // Found by the job_config fuzz target: a key set on a scalar escaped as yaml-cpp's
  // BadSubscript ("operator[] call on a scalar").
  auto on_scalar = Errors(file, {"corpus.path.x=1"});
  ASSERT_EQ(on_scalar.size(), 1u);
  EXPECT_THAT(on_scalar[0].key, HasSubstr("--set corpus.path.x=1"));
  EXPECT_THAT(on_scalar[0].message, HasSubstr("corpus.path is not a mapping"));

  auto malformed = Errors(file, {"corpus.limit"});
  ASSERT_EQ(malformed.size(), 1u);
  EXPECT_THAT(malformed[0].message, HasSubstr("key.path=value"));
}

TEST(JobConfig, SetPathsResolveAgainstTheWorkingDirectory) {
  Fixture f;
  const std::string file = f.Write(kGood);
  StageRegistry reg = TestRegistry();
  JobConfig job = LoadJobConfig(file, {"corpus.path=rel/corpus"}, reg);
  EXPECT_EQ(job.corpus.path, (std::filesystem::current_path() / "rel/corpus").string());
}

TEST(JobConfig, YamlSyntaxErrorAndMissingFile) {
  Fixture f;
  auto syntax = Errors(f.Write("corpus: {path: corpus\nstages: [load]\n"));
  ASSERT_EQ(syntax.size(), 1u);
  EXPECT_THAT(syntax[0].message, HasSubstr("YAML syntax error"));
  EXPECT_GT(syntax[0].line, 0);
  auto missing = Errors((f.dir / "nope.yaml").string());
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_THAT(missing[0].ToString(), HasSubstr("nope.yaml: job file not found"));
}

}  // namespace
}  // namespace ikeer::curation
