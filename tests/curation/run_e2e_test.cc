// End-to-end runs of `ikeer run` on a generated demo corpus, with the test plug-in's stages:
// listings, exit codes, determinism across thread counts, kill-and-resume at every commit step,
// refusal to resume into a changed config, --shard + merge, status.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "common/run_fixture.h"
#include "common/test_util.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

constexpr int kSequences = 16;
constexpr double kSeconds = 6;
constexpr int kSeed = 11;

fs::path Corpus() { return DemoCorpus(kSequences, kSeconds, kSeed); }

// The demo corpus's truth, for the expectations below.
json Defects() { return json::parse(ReadTextFile(Corpus() / "defects.json")); }

std::string RunArgs(const fs::path& job, const fs::path& out, const std::string& extra = "") {
  return "run " + job.string() + " --out " + out.string() + " " + extra;
}

// An uninterrupted reference run, made once per process.
const SampleSet& ReferenceSamples() {
  static const SampleSet samples = [] {
    static ScratchDir dir("e2e-ref");
    const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*"));
    CommandResult r = RunIkeer(RunArgs(job, dir / "out", "--threads 2"));
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
    return ReadAllSamples(dir / "out");
  }();
  return samples;
}

TEST(RunE2E, WritesShardsListingsAndReportsForEverySequence) {
  ScratchDir dir("e2e-basic");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*"));
  const fs::path out = dir / "out";
  CommandResult r = RunIkeer(RunArgs(job, out));
  EXPECT_THAT(r.output, HasSubstr("output: " + out.string()));

  const auto manifest = ReadLines(out / "manifest.jsonl");
  const auto rejected = ReadLines(out / "rejected.jsonl");
  EXPECT_EQ(manifest.size() + rejected.size(), static_cast<size_t>(kSequences));
  std::set<std::string> ids;
  for (const auto& line : manifest) {
    json row = json::parse(line);
    ids.insert(row["id"].get<std::string>());
    ASSERT_EQ(row["samples"].size(), 1u);
    EXPECT_TRUE(fs::exists(out / "shards" / row["samples"][0]["shard"].get<std::string>()));
    EXPECT_GT(row["frames"].get<int>(), 0);
  }
  std::map<std::string, std::string> defect_of;
  // (A named copy: a range-for over a member of the temporary would read freed memory.)
  const json defects = Defects();
  for (const auto& d : defects["sequences"]) defect_of[d["id"]] = d.value("defect", "clean");
  bool any_fail = false;
  for (const auto& line : rejected) {
    json row = json::parse(line);
    const std::string id = row["id"];
    ids.insert(id);
    EXPECT_FALSE(row["reason"].get<std::string>().empty());
    EXPECT_FALSE(row["stage"].get<std::string>().empty());
    if (row["decision"] == "fail") {
      any_fail = true;
      EXPECT_FALSE(row["details"].get<std::string>().empty());
      // Without the plausibility filter only broken inputs fail, and a broken file names itself.
      EXPECT_NE(defect_of[id], "clean") << id << ": " << row.dump();
      if (defect_of[id] == "truncated_npz") {
        EXPECT_EQ(row["stage"], "load");
        EXPECT_EQ(row["reason"], "unreadable_motion");
        EXPECT_THAT(row["details"].get<std::string>(), HasSubstr(id + ".npz"));
      }
    } else {
      EXPECT_EQ(row["reason"], "matched_pattern") << row.dump();
    }
  }
  // Some sequences failed: the run goes on, and says so in its exit code.
  EXPECT_EQ(r.exit_code, any_fail ? 3 : 0) << r.output;
  EXPECT_EQ(ids.size(), static_cast<size_t>(kSequences));
  for (const std::string& id : ids) EXPECT_TRUE(fs::exists(out / "reports" / (id + ".json"))) << id;

  const json stats = json::parse(ReadTextFile(out / "stats.json"));
  EXPECT_EQ(stats["sequences"]["kept"].get<size_t>(), manifest.size());
  EXPECT_EQ(
      stats["sequences"]["dropped"].get<size_t>() + stats["sequences"]["failed"].get<size_t>(),
      rejected.size());
  EXPECT_TRUE(stats["complete"].get<bool>());
  ASSERT_FALSE(stats["stages"].empty());
  EXPECT_EQ(stats["stages"][0]["stage"], "load");
  EXPECT_EQ(stats["stages"][0]["in"].get<int>(), kSequences);

  // Shards: size-bounded (2 samples each), named {split}-{task:03d}-{shard:05d}.tar, nothing else.
  EXPECT_THAT(NonShardFiles(out), ::testing::IsEmpty());
  const SampleSet samples = ReadAllSamples(out);
  EXPECT_EQ(samples.size(), manifest.size());
  for (const auto& e : fs::directory_iterator(out / "shards")) {
    EXPECT_THAT(e.path().filename().string(),
                ::testing::MatchesRegex("(train|val|test|additional|unknown)-000-[0-9]{5}\\.tar"));
  }
  // A wids index per split lists every shard with its sample count.
  size_t indexed = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().string().find(".index.json") == std::string::npos) continue;
    json index = json::parse(ReadTextFile(e.path()));
    EXPECT_EQ(index["__kind__"], "wids-shard-index-v1");
    for (const auto& s : index["shardlist"]) {
      EXPECT_TRUE(fs::exists(out / s["url"].get<std::string>()));
      indexed += s["nsamples"].get<size_t>();
    }
  }
  EXPECT_EQ(indexed, samples.size());
}

TEST(RunE2E, SameBytesWithOneOrTwoThreads) {
  ScratchDir dir("e2e-threads");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*"));
  CommandResult r1 = RunIkeer(RunArgs(job, dir / "one", "--threads 1"));
  CommandResult r2 = RunIkeer(RunArgs(job, dir / "two", "--threads 2"));
  ASSERT_EQ(r1.exit_code, r2.exit_code) << r1.output << r2.output;
  std::vector<std::string> names1, names2;
  for (const auto& e : fs::directory_iterator(dir / "one" / "shards")) {
    names1.push_back(e.path().filename().string());
  }
  for (const auto& e : fs::directory_iterator(dir / "two" / "shards")) {
    names2.push_back(e.path().filename().string());
  }
  std::sort(names1.begin(), names1.end());
  std::sort(names2.begin(), names2.end());
  ASSERT_EQ(names1, names2);
  ASSERT_FALSE(names1.empty());
  for (const std::string& n : names1) {
    EXPECT_EQ(ReadTextFile(dir / "one" / "shards" / n), ReadTextFile(dir / "two" / "shards" / n))
        << n << " differs between 1 and 2 threads";
  }
  EXPECT_EQ(ReadTextFile(dir / "one" / "manifest.jsonl"),
            ReadTextFile(dir / "two" / "manifest.jsonl"));
  EXPECT_TRUE(SameSamples(ReadAllSamples(dir / "one"), ReferenceSamples()));
}

// Killed with SIGKILL at a commit step and run again: nothing lost, nothing duplicated, no
// partial shard visible, and the same samples, byte for byte, as an uninterrupted run.
class KillAndResume : public ::testing::TestWithParam<std::string> {};

TEST_P(KillAndResume, FinishesWithTheSameSamples) {
  ScratchDir dir("e2e-kill");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*"));
  const fs::path out = dir / "out";
  CommandResult killed = RunIkeer(RunArgs(job, out, "--threads 2"), "IKEER_FAULT=" + GetParam());
  ASSERT_EQ(killed.exit_code, 128 + 9) << "expected the fault point to SIGKILL the run\n"
                                       << killed.output;
  // What a reader sees right after the crash: only complete shards.
  for (const auto& [key, members] : ReadAllSamples(out)) {
    EXPECT_TRUE(members.count("json")) << key;
  }
  CommandResult resumed = RunIkeer(RunArgs(job, out, "--threads 2"));
  ASSERT_TRUE(resumed.exit_code == 0 || resumed.exit_code == 3) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("pending 0"));
  EXPECT_THAT(NonShardFiles(out), ::testing::IsEmpty());
  EXPECT_TRUE(SameSamples(ReadAllSamples(out), ReferenceSamples()));
  const auto manifest = ReadLines(out / "manifest.jsonl");
  const auto rejected = ReadLines(out / "rejected.jsonl");
  EXPECT_EQ(manifest.size(), ReferenceSamples().size());
  EXPECT_EQ(manifest.size() + rejected.size(), static_cast<size_t>(kSequences));
}

INSTANTIATE_TEST_SUITE_P(AtEveryCommitStep, KillAndResume,
                         ::testing::Values("sample_added:1", "sample_added:4", "shard_renamed:1",
                                           "shard_renamed:2", "kept_committed:1",
                                           "kept_committed:2", "rejected_committed:1"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n) c = std::isalnum(c) ? c : '_';
                           return n;
                         });

// A real `kill -9` from outside at arbitrary moments (slowed-down stages), twice in a row.
TEST(RunE2E, ExternalSigkillAtRandomMomentsThenResume) {
  ScratchDir dir("e2e-sigkill");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*", 60));
  const fs::path out = dir / "out";
  // The stage delay is part of the config (and of every sample's config hash): its own reference.
  CommandResult ref = RunIkeer(RunArgs(job, dir / "ref", "--threads 2"));
  ASSERT_TRUE(ref.exit_code == 0 || ref.exit_code == 3) << ref.output;
  for (double after_s : {0.4, 0.9}) {
    const std::string cmd = IkeerBinary().string() + " " + RunArgs(job, out, "--threads 2") +
                            " & pid=$!; sleep " + std::to_string(after_s) +
                            "; kill -9 $pid; wait $pid";
    CommandResult r = RunCommand(cmd);
    (void)r;  // it may have finished before the kill on a fast machine; both are fine
  }
  CommandResult resumed = RunIkeer(RunArgs(job, out, "--threads 2"));
  ASSERT_TRUE(resumed.exit_code == 0 || resumed.exit_code == 3) << resumed.output;
  EXPECT_THAT(NonShardFiles(out), ::testing::IsEmpty());
  EXPECT_TRUE(SameSamples(ReadAllSamples(out), ReadAllSamples(dir / "ref")));
}

TEST(RunE2E, RefusesToResumeIntoAChangedConfigUnlessRestarted) {
  ScratchDir dir("e2e-changed");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*"));
  const fs::path out = dir / "out";
  CommandResult first = RunIkeer(RunArgs(job, out));
  ASSERT_TRUE(first.exit_code == 0 || first.exit_code == 3) << first.output;
  CommandResult changed =
      RunIkeer(RunArgs(job, out, "--set stages.drop_by_id.params.pattern=nothing"));
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_THAT(changed.output, HasSubstr("refusing to resume"));
  EXPECT_THAT(changed.output, HasSubstr("config_hash"));
  EXPECT_THAT(changed.output, HasSubstr("stages[3].params.pattern"));
  CommandResult restarted =
      RunIkeer(RunArgs(job, out, "--restart --set stages.drop_by_id.params.pattern=nothing"));
  EXPECT_TRUE(restarted.exit_code == 0 || restarted.exit_code == 3) << restarted.output;
  // The same config again resumes with nothing to do.
  CommandResult again =
      RunIkeer(RunArgs(job, out, "--set stages.drop_by_id.params.pattern=nothing --threads 1"));
  EXPECT_TRUE(again.exit_code == 0 || again.exit_code == 3) << again.output;
  EXPECT_THAT(again.output, HasSubstr("0 now"));
}

TEST(RunE2E, ShardedTasksMergeToTheSingleRunSamples) {
  ScratchDir dir("e2e-shard");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*"));
  const fs::path out = dir / "out";
  CommandResult t0 = RunIkeer(RunArgs(job, out, "--shard 0/2"));
  EXPECT_THAT(t0.output, HasSubstr("task 0/2"));
  CommandResult early = RunIkeer("merge " + out.string());
  EXPECT_NE(early.exit_code, 0);
  EXPECT_THAT(early.output, HasSubstr("INCOMPLETE"));
  CommandResult t1 = RunIkeer(RunArgs(job, out, "--shard 1/2"));
  CommandResult merged = RunIkeer("merge " + out.string());
  EXPECT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_TRUE(SameSamples(ReadAllSamples(out), ReferenceSamples()));
  EXPECT_EQ(ReadLines(out / "manifest.jsonl").size(), ReferenceSamples().size());
  // SLURM_ARRAY_TASK_ID/COUNT select the task when --shard is not given.
  CommandResult env_task =
      RunIkeer(RunArgs(job, out), "SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2");
  EXPECT_THAT(env_task.output, HasSubstr("task 1/2"));
  EXPECT_THAT(env_task.output, HasSubstr("0 now"));
}

TEST(RunE2E, StatusCountsStatesAndReasons) {
  ScratchDir dir("e2e-status");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*"));
  const fs::path out = dir / "out";
  RunIkeer(RunArgs(job, out, "--stop-after 3"));
  CommandResult partial = RunIkeer("status " + out.string());
  EXPECT_EQ(partial.exit_code, 0) << partial.output;
  EXPECT_THAT(partial.output, HasSubstr("pending 13"));
  EXPECT_THAT(partial.output, HasSubstr("left: run again to resume"));
  RunIkeer(RunArgs(job, out));
  CommandResult done = RunIkeer("status " + out.string());
  EXPECT_THAT(done.output, HasSubstr("pending 0"));
  EXPECT_THAT(done.output, HasSubstr("drop_by_id/matched_pattern"));
  EXPECT_THAT(done.output, HasSubstr("nothing left to do"));
}

TEST(RunE2E, ConfigAndPluginErrorsExitBeforeAnyWork) {
  ScratchDir dir("e2e-cfgerr");
  const fs::path out = dir / "out";
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages(), "");
  CommandResult bad_key = RunIkeer(RunArgs(job, out, "--set stages.load.params.nfft=3"));
  EXPECT_EQ(bad_key.exit_code, 2);
  EXPECT_THAT(bad_key.output, HasSubstr("stages[0] (load).params.nfft: unknown parameter"));
  EXPECT_FALSE(fs::exists(out));

  WriteTextFile(dir / "bad_plugin.yaml", "corpus: {path: " + Corpus().string() +
                                             "}\nplugins: [nope/libmissing.so]\n"
                                             "stages: [load]\n");
  CommandResult missing =
      RunIkeer("run " + (dir / "bad_plugin.yaml").string() + " --out " + out.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("libmissing.so: file not found"));

  WriteTextFile(dir / "no_entry.yaml", "corpus: {path: " + Corpus().string() + "}\nplugins: [" +
                                           std::string(IKEER_TEST_NO_ENTRY_PLUGIN) +
                                           "]\nstages: [load]\n");
  CommandResult no_entry =
      RunIkeer("run " + (dir / "no_entry.yaml").string() + " --out " + out.string());
  EXPECT_EQ(no_entry.exit_code, 2);
  EXPECT_THAT(no_entry.output, HasSubstr("no entry point 'ikeer_plugin_register'"));
  EXPECT_FALSE(fs::exists(out));

  CommandResult stages = RunIkeer("stages " + job.string());
  EXPECT_EQ(stages.exit_code, 0);
  EXPECT_THAT(stages.output, HasSubstr("synthetic_retarget: test plug-in"));
  EXPECT_THAT(stages.output, HasSubstr("delay_ms (int, default 0, [0, 10000])"));
}

}  // namespace
}  // namespace ikeer::testing

namespace ikeer::testing {
namespace {

TEST(RunE2E, SetFlagsTakeOneValueEachAndMayPrecedeTheJobFile) {
  ScratchDir dir("e2e-setorder");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages());
  CommandResult r = RunIkeer("run --set corpus.limit=3 --set corpus.splits=[train] " +
                             job.string() + " --out " + (dir / "out").string());
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr(": 3 sequences"));
  for (const auto& line : ReadLines(dir / "out" / "manifest.jsonl")) {
    EXPECT_EQ(json::parse(line)["split"], "train");
  }
}

}  // namespace
}  // namespace ikeer::testing
