// `ikeer submit` without a cluster: the generated sbatch scripts (array range, shard arguments,
// the merge job's afterany dependency), quoting checked by running the scripts through bash
// with a stand-in ikeer that prints the arguments it received, and the command itself — dry
// run, config errors before anything is written, and the two sbatch calls, made against a
// stand-in sbatch on PATH. The real cluster is tests/slurm/slurm_cluster_test.sh.
#include "curation/slurm_submit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "common/run_fixture.h"
#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using ::testing::Not;

// Single-quotes a word for the /bin/sh that RunCommand uses (test-side, to pass odd paths).
std::string Sh(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> Lines(const std::string& text) { return Split(text, '\n'); }

curation::SlurmJobSpec PlainSpec() {
  curation::SlurmJobSpec spec;
  spec.ikeer_binary = "/opt/ikeer/bin/ikeer";
  spec.config_file = "/jobs/demo.yaml";
  spec.out_dir = "/data/out";
  spec.work_dir = "/home/me";
  spec.job_name = "demo";
  spec.tasks = 3;
  spec.cpus_per_task = 2;
  spec.partition = "debug";
  spec.time = "1:30:00";
  return spec;
}

TEST(SlurmScripts, ArrayScriptRequestsOneTaskPerShard) {
  const std::string script = curation::ArrayScript(PlainSpec());
  const auto lines = Lines(script);
  EXPECT_EQ(lines.at(0), "#!/bin/bash");
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --array=0-2"));
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --job-name=ikeer-demo"));
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --cpus-per-task=2"));
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --ntasks=1"));
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --partition=debug"));
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --time=1:30:00"));
  EXPECT_THAT(lines, ::testing::Contains("#SBATCH --output=\"/data/out/logs/slurm-%A_%a.out\""));
  EXPECT_THAT(script, HasSubstr("exec /opt/ikeer/bin/ikeer run /jobs/demo.yaml --out /data/out "
                                "--shard \"${SLURM_ARRAY_TASK_ID}/3\" --threads 2\n"));
  // One task: the array is 0-0 and the shard 0/1.
  curation::SlurmJobSpec one = PlainSpec();
  one.tasks = 1;
  EXPECT_THAT(curation::ArrayScript(one), HasSubstr("#SBATCH --array=0-0\n"));
  EXPECT_THAT(curation::ArrayScript(one), HasSubstr("/1\" --threads"));
  // No partition or time: the cluster's defaults (no directive at all).
  one.partition.clear();
  one.time.clear();
  EXPECT_THAT(curation::ArrayScript(one), Not(HasSubstr("--partition")));
  EXPECT_THAT(curation::ArrayScript(one), Not(HasSubstr("--time")));
}

// sbatch reads #SBATCH directives only until the first command line; anything after it would be
// silently ignored.
TEST(SlurmScripts, DirectivesComeBeforeTheFirstCommand) {
  for (const std::string& script :
       {curation::ArrayScript(PlainSpec()), curation::MergeScript(PlainSpec())}) {
    bool in_header = true;
    int directives = 0;
    for (const std::string& line : Lines(script)) {
      if (line.empty()) continue;
      if (line[0] != '#') in_header = false;
      if (line.rfind("#SBATCH", 0) == 0) {
        EXPECT_TRUE(in_header) << "directive after the first command: " << line;
        ++directives;
      }
    }
    EXPECT_GE(directives, 3) << script;
  }
}

TEST(SlurmScripts, MergeJobWaitsForTheWholeArrayHoweverItEnds) {
  const curation::SlurmJobSpec spec = PlainSpec();
  const std::string script = curation::MergeScript(spec);
  EXPECT_THAT(script, HasSubstr("#SBATCH --job-name=ikeer-demo-merge\n"));
  EXPECT_THAT(script, HasSubstr("#SBATCH --output=\"/data/out/logs/slurm-merge-%j.out\"\n"));
  EXPECT_THAT(script, HasSubstr("exec /opt/ikeer/bin/ikeer merge /data/out\n"));
  EXPECT_THAT(script, Not(HasSubstr("--array")));
  // afterany, not afterok: a failed or cancelled task must not leave the merge pending forever.
  EXPECT_THAT(curation::MergeSubmitCommand(spec, "sbatch", "4242"),
              ElementsAre("sbatch", "--parsable", "--dependency=afterany:4242",
                          "/data/out/slurm/merge.sh"));
  EXPECT_THAT(curation::ArraySubmitCommand(spec, "/usr/bin/sbatch"),
              ElementsAre("/usr/bin/sbatch", "--parsable", "/data/out/slurm/array.sh"));
}

// The oracle is bash itself: the script runs with a stand-in ikeer that prints its working
// folder and every argument it got, NUL-separated.
TEST(SlurmScripts, ArgumentsSurviveTheShellVerbatim) {
  ScratchDir dir("slurm-quote");
  const std::string odd = "a b'c\"d $HOME `x` ;&*?";
  const fs::path bin_dir = dir / ("bin " + odd);
  const fs::path work_dir = dir / ("work " + odd);
  fs::create_directories(bin_dir);
  fs::create_directories(work_dir);
  const fs::path fake = bin_dir / "fake ikeer";
  WriteTextFile(fake, "#!/bin/sh\nprintf '%s\\0' \"$PWD\" \"$@\"\n");
  fs::permissions(fake, fs::perms::owner_all);

  curation::SlurmJobSpec spec = PlainSpec();
  spec.ikeer_binary = fake.string();
  spec.config_file = (dir / ("jobs " + odd + "\\ back") / "job.yaml").string();
  spec.out_dir = (dir / ("out " + odd + " 100%")).string();
  spec.work_dir = work_dir.string();
  spec.overrides = {"corpus.path=/data/BEAT 2/it's \"here\"", "name=two\nlines $(false)",
                    "output.shard_max_mb=64"};

  const fs::path array = dir / "array.sh";
  const fs::path merge = dir / "merge.sh";
  WriteTextFile(array, curation::ArrayScript(spec));
  WriteTextFile(merge, curation::MergeScript(spec));
  for (const fs::path& script : {array, merge}) {
    CommandResult syntax = RunCommand("bash -n " + Sh(script.string()));
    EXPECT_EQ(syntax.exit_code, 0) << script << ":\n" << syntax.output;
  }

  CommandResult ran = RunCommand("SLURM_ARRAY_TASK_ID=1 bash " + Sh(array.string()));
  ASSERT_EQ(ran.exit_code, 0) << ran.output;
  std::vector<std::string> got = Split(ran.output, '\0');
  ASSERT_FALSE(got.empty());
  got.pop_back();  // after the last NUL
  EXPECT_THAT(got, ElementsAreArray(std::vector<std::string>{
                       work_dir.string(), "run", spec.config_file, "--out", spec.out_dir, "--shard",
                       "1/3", "--threads", "2", "--set", spec.overrides[0], "--set",
                       spec.overrides[1], "--set", spec.overrides[2]}));

  CommandResult merged = RunCommand("bash " + Sh(merge.string()));
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  got = Split(merged.output, '\0');
  got.pop_back();
  EXPECT_THAT(got, ElementsAre(work_dir.string(), "merge", spec.out_dir));

  // Without SLURM_ARRAY_TASK_ID (not inside an array task) the script stops instead of running
  // an undefined shard (set -u).
  CommandResult outside = RunCommand("env -u SLURM_ARRAY_TASK_ID bash " + Sh(array.string()));
  EXPECT_NE(outside.exit_code, 0);
}

// What sbatch's own script parser needs (checked against a real sbatch in the cluster test):
// double quotes group a value with spaces, \" is a literal quote, %% a literal percent.
TEST(SlurmScripts, SbatchValuesAreDoubleQuotedAndPatternsEscaped) {
  EXPECT_EQ(curation::SbatchQuote("/a b/it's \"x\""), "\"/a b/it's \\\"x\\\"\"");
  EXPECT_EQ(curation::EscapeSlurmPattern("/runs/100%/x%j"), "/runs/100%%/x%%j");
  curation::SlurmJobSpec spec = PlainSpec();
  spec.out_dir = "/runs/a \"b\" 5%";
  EXPECT_THAT(curation::ArrayScript(spec),
              HasSubstr("#SBATCH --output=\"/runs/a \\\"b\\\" 5%%/logs/slurm-%A_%a.out\"\n"));
  // Shell words: unchanged when plain, else single-quoted with '\'' for a quote.
  EXPECT_EQ(curation::ShellQuote("/usr/bin/ikeer"), "/usr/bin/ikeer");
  EXPECT_EQ(curation::ShellQuote("k=v,w:1"), "k=v,w:1");
  EXPECT_EQ(curation::ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(curation::ShellQuote(""), "''");
  // A job name cannot break out of its comment line or the #SBATCH value.
  spec.job_name = "evil\n#SBATCH --array=0-999 x";
  const std::string script = curation::ArrayScript(spec);
  EXPECT_THAT(script, Not(HasSubstr("\n#SBATCH --array=0-999")));
  EXPECT_THAT(script, HasSubstr("#SBATCH --job-name=ikeer-evil__SBATCH_--array_0-999_x\n"));
}

TEST(SlurmScripts, RejectsSpecsSlurmCannotExpress) {
  auto message = [](const curation::SlurmJobSpec& spec) -> std::string {
    try {
      curation::CheckSlurmJobSpec(spec);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message(PlainSpec()), "");
  curation::SlurmJobSpec s = PlainSpec();
  s.tasks = 0;
  EXPECT_THAT(message(s), HasSubstr("--tasks"));
  s = PlainSpec();
  s.cpus_per_task = 0;
  EXPECT_THAT(message(s), HasSubstr("--cpus-per-task"));
  s = PlainSpec();
  s.config_file = "jobs/demo.yaml";
  EXPECT_THAT(message(s), HasSubstr("config: 'jobs/demo.yaml' is not an absolute path"));
  s = PlainSpec();
  s.partition = "debug --exclusive";
  EXPECT_THAT(message(s), HasSubstr("--partition"));
  s = PlainSpec();
  s.time = "4h\"";
  EXPECT_THAT(message(s), HasSubstr("--time"));
  s = PlainSpec();
  s.out_dir = "/data/back\\slash";
  EXPECT_THAT(message(s), HasSubstr("backslash"));
  EXPECT_THROW(curation::ArrayScript(s), Error);
}

TEST(SlurmScripts, ParsesSbatchParsableOutput) {
  EXPECT_EQ(curation::ParseSbatchJobId("123\n"), "123");
  EXPECT_EQ(curation::ParseSbatchJobId("77;cluster_a\n"), "77");
  EXPECT_THROW(curation::ParseSbatchJobId("sbatch: error: Batch job submission failed\n"), Error);
  EXPECT_THROW(curation::ParseSbatchJobId(""), Error);
  EXPECT_THROW(curation::ParseSbatchJobId("12x\n"), Error);
}

// ---- the `ikeer submit` command ------------------------------------------------------------

fs::path Corpus() { return DemoCorpus(4, 6, 3); }

// A stand-in sbatch: records each call's arguments (one per line, "--" after each call) and
// prints job ids 100, 101, ... like `sbatch --parsable`.
fs::path FakeSbatch(const fs::path& dir) {
  fs::create_directories(dir);
  WriteTextFile(dir / "sbatch",
                "#!/bin/sh\n"
                "d=$(dirname \"$0\")\n"
                "n=$(cat \"$d/next\" 2>/dev/null || echo 100)\n"
                "echo $((n + 1)) > \"$d/next\"\n"
                "for a in \"$@\"; do printf '%s\\n' \"$a\" >> \"$d/calls\"; done\n"
                "echo -- >> \"$d/calls\"\n"
                "echo \"$n\"\n");
  fs::permissions(dir / "sbatch", fs::perms::owner_all);
  return dir;
}

TEST(SlurmSubmitCli, DryRunPrintsBothScriptsAndWritesNothing) {
  ScratchDir dir("slurm-dry");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages());
  const fs::path out = dir / "out dir's \"x\"";
  const fs::path fake = FakeSbatch(dir / "fakebin");
  CommandResult r = RunIkeer("submit " + Sh(job.string()) + " --tasks 3 --out " + Sh(out.string()) +
                                 " --cpus-per-task 2 --set run.progress=log --dry-run",
                             "PATH=" + Sh(fake.string()) + ":\"$PATH\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("# " + (out / "slurm" / "array.sh").string() + "\n"));
  EXPECT_THAT(r.output, HasSubstr("# " + (out / "slurm" / "merge.sh").string() + "\n"));
  EXPECT_THAT(r.output, HasSubstr("#SBATCH --array=0-2\n"));
  EXPECT_THAT(r.output, HasSubstr("#SBATCH --cpus-per-task=2\n"));
  EXPECT_THAT(r.output, HasSubstr("#SBATCH --output=\"" + dir.path().string() +
                                  "/out dir's \\\"x\\\"/logs/slurm-%A_%a.out\""));
  EXPECT_THAT(r.output, HasSubstr(" run " + job.string() + " --out '" + dir.path().string() +
                                  "/out dir'\\''s \"x\"' --shard \"${SLURM_ARRAY_TASK_ID}/3\" "
                                  "--threads 2 --set run.progress=log\n"));
  EXPECT_THAT(r.output, HasSubstr("--dependency=afterany:ARRAY_JOB_ID "));
  EXPECT_THAT(r.output, HasSubstr(" merge '" + dir.path().string()));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fake / "calls"));
}

TEST(SlurmSubmitCli, ConfigErrorExitsTwoBeforeAnythingIsWrittenOrSubmitted) {
  ScratchDir dir("slurm-cfgerr");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages());
  const fs::path out = dir / "out";
  const fs::path fake = FakeSbatch(dir / "fakebin");
  const std::string path_env = "PATH=" + Sh(fake.string()) + ":\"$PATH\"";
  CommandResult bad_key = RunIkeer("submit " + job.string() + " --tasks 2 --out " + out.string() +
                                       " --set stages.load.params.nfft=3",
                                   path_env);
  EXPECT_EQ(bad_key.exit_code, 2) << bad_key.output;
  EXPECT_THAT(bad_key.output, HasSubstr("stages[0] (load).params.nfft: unknown parameter"));
  CommandResult no_file = RunIkeer(
      "submit " + (dir / "nope.yaml").string() + " --tasks 2 --out " + out.string(), path_env);
  EXPECT_EQ(no_file.exit_code, 2) << no_file.output;
  // What `ikeer run` checks at start-up beyond the file: the corpus must open.
  const fs::path no_corpus_dir = dir / "no-corpus";
  fs::create_directories(no_corpus_dir);
  const fs::path no_corpus_job =
      WriteTestJob(no_corpus_dir, dir / "missing corpus", DefaultTestStages());
  CommandResult no_corpus =
      RunIkeer("submit " + no_corpus_job.string() + " --tasks 2 --out " + out.string(), path_env);
  EXPECT_EQ(no_corpus.exit_code, 2) << no_corpus.output;
  EXPECT_THAT(no_corpus.output, HasSubstr("corpus.path"));
  CommandResult bad_partition =
      RunIkeer("submit " + job.string() + " --tasks 2 --out " + out.string() + " --partition 'a b'",
               path_env);
  EXPECT_EQ(bad_partition.exit_code, 2) << bad_partition.output;
  EXPECT_THAT(bad_partition.output, HasSubstr("--partition"));
  CommandResult zero_tasks =
      RunIkeer("submit " + job.string() + " --tasks 0 --out " + out.string(), path_env);
  EXPECT_EQ(zero_tasks.exit_code, 2) << zero_tasks.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fake / "calls"));
}

TEST(SlurmSubmitCli, SubmitsArrayThenMergeWithAfteranyDependency) {
  ScratchDir dir("slurm-submit");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages());
  const fs::path out = dir / "out";
  const fs::path fake = FakeSbatch(dir / "fakebin");
  CommandResult r = RunIkeer("submit " + job.string() + " --tasks 2 --out " + out.string(),
                             "PATH=" + Sh(fake.string()) + ":\"$PATH\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("array job 100: 2 task(s) of 1 CPU(s)"));
  EXPECT_THAT(r.output, HasSubstr("merge job 101: after the array (afterany:100)"));
  const std::string array = (out / "slurm" / "array.sh").string();
  const std::string merge = (out / "slurm" / "merge.sh").string();
  EXPECT_THAT(Lines(ReadTextFile(fake / "calls")),
              ElementsAre("--parsable", array, "--", "--parsable", "--dependency=afterany:100",
                          merge, "--", ""));
  // The scripts on disk are what the dry run shows; Slurm needs the log folder to exist.
  EXPECT_THAT(ReadTextFile(array), HasSubstr("#SBATCH --array=0-1\n"));
  EXPECT_THAT(ReadTextFile(array), HasSubstr(IkeerBinary().string() + " run " + job.string()));
  EXPECT_THAT(ReadTextFile(merge), HasSubstr(" merge " + out.string() + "\n"));
  EXPECT_TRUE(fs::is_directory(out / "logs"));
  struct stat st;
  ASSERT_EQ(::stat(array.c_str(), &st), 0);
  EXPECT_TRUE(st.st_mode & S_IXUSR);
}

TEST(SlurmSubmitCli, MissingSbatchIsAClearError) {
  ScratchDir dir("slurm-nosbatch");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages());
  const fs::path empty = dir / "emptybin";
  fs::create_directories(empty);
  CommandResult r =
      RunIkeer("submit " + job.string() + " --tasks 2 --out " + (dir / "out").string(),
               "PATH=" + Sh(empty.string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sbatch not found on PATH"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Every task of a resubmission with another task count would refuse the folder; submit says so
// once, up front.
TEST(SlurmSubmitCli, RefusesATaskCountThatDoesNotMatchTheRunFolder) {
  ScratchDir dir("slurm-resume");
  const fs::path job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages());
  const fs::path out = dir / "out";
  CommandResult t0 =
      RunIkeer("run " + job.string() + " --out " + out.string() + " --shard 0/2 --threads 1");
  ASSERT_TRUE(t0.exit_code == 0 || t0.exit_code == 3) << t0.output;
  CommandResult other =
      RunIkeer("submit " + job.string() + " --tasks 3 --out " + out.string() + " --dry-run");
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_THAT(other.output, HasSubstr("holds a run of 2 task(s); resume it with --tasks 2"));
  CommandResult changed = RunIkeer("submit " + job.string() + " --tasks 2 --out " + out.string() +
                                   " --set output.write_audio=false --dry-run");
  EXPECT_EQ(changed.exit_code, 2) << changed.output;
  EXPECT_THAT(changed.output, HasSubstr("different settings"));
  CommandResult same =
      RunIkeer("submit " + job.string() + " --tasks 2 --out " + out.string() + " --dry-run");
  EXPECT_EQ(same.exit_code, 0) << same.output;
}

}  // namespace
}  // namespace ikeer::testing
