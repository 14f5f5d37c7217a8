// What a long run does when its environment fails: the output disk fills up, the output folder
// turns read-only, the output folder cannot be written at all, the ledger is damaged. In every
// case the run must stop (or refuse to start) with a message that names the file and the
// system's reason, keep what it had committed (ledger intact, committed shards unchanged, no
// temporaries), and — once the cause is gone — resume to exactly the samples an uninterrupted
// run writes.
//
// The disk is a real small tmpfs mounted by the test and the read-only folder a real permission
// change seen by an unprivileged process (setpriv to `nobody`: root ignores permissions), so
// these tests need root; they skip, saying why, otherwise.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/run_fixture.h"
#include "common/test_util.h"
#include "curation/ledger.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kSequences = 12;
constexpr double kSeconds = 6;
constexpr int kSeed = 16;

fs::path Corpus() { return DemoCorpus(kSequences, kSeconds, kSeed); }

std::string RunArgs(const fs::path& job, const fs::path& out, const std::string& extra = "") {
  return "run " + job.string() + " --out " + out.string() + " --threads 2 " + extra;
}

bool Finished(const CommandResult& r) { return r.exit_code == 0 || r.exit_code == 3; }

// The job of every test here and its uninterrupted result, made once. `delay_ms` slows the
// synthetic stage so a run lasts long enough to be interfered with; it is part of the config,
// so every test uses the same value.
struct Reference {
  fs::path job;
  SampleSet samples;
  std::vector<std::string> manifest;
};
const Reference& Ref() {
  static ScratchDir dir("faults-ref");
  static const Reference ref = [] {
    Reference r;
    r.job = WriteTestJob(dir.path(), Corpus(), DefaultTestStages("*_0_9*", 40));
    // Readable by the unprivileged user of the read-only tests.
    fs::permissions(dir.path(), fs::perms::all, fs::perm_options::add);
    CommandResult run = RunIkeer(RunArgs(r.job, dir / "out"));
    EXPECT_TRUE(Finished(run)) << run.output;
    r.samples = ReadAllSamples(dir / "out");
    r.manifest = ReadLines(dir / "out" / "manifest.jsonl");
    EXPECT_GE(r.samples.size(), 6u) << "the reference run should keep most sequences";
    return r;
  }();
  return ref;
}

// The kept sequences the ledger of task 0 lists, by shard; opening it read-only runs SQLite's
// quick_check, so this also asserts the ledger is intact.
std::map<std::string, std::vector<std::string>> KeptByShard(const fs::path& out) {
  std::map<std::string, std::vector<std::string>> kept;
  curation::LedgerOptions options;
  options.read_only = true;
  curation::Ledger ledger(out / "ledger" / "task-000.sqlite", options);
  ledger.ForEachRow([&](const curation::LedgerRow& row) { kept[row.shard].push_back(row.id); },
                    curation::SequenceState::kKept);
  return kept;
}

// Everything the ledger says is committed is on disk, complete and byte-identical to the
// reference; nothing half-written is left in shards/ — except, when the folder itself became
// unwritable, a temporary the run could no longer delete (a dot-file no reader takes for a
// shard; the next run removes it).
void ExpectCommittedIntact(const fs::path& out, bool folder_unwritable = false) {
  const auto kept = KeptByShard(out);
  const SampleSet on_disk = ReadAllSamples(out);
  size_t committed = 0;
  for (const auto& [shard, ids] : kept) {
    if (shard.empty()) continue;
    EXPECT_TRUE(fs::exists(out / "shards" / shard)) << shard << " is committed but missing";
    committed += ids.size();
  }
  for (const auto& [key, members] : on_disk) {
    auto it = Ref().samples.find(key);
    ASSERT_NE(it, Ref().samples.end()) << key << " is not a sample of the reference run";
    EXPECT_EQ(members, it->second) << key << " differs from the reference run's sample";
  }
  for (const std::string& name : NonShardFiles(out)) {
    EXPECT_TRUE(folder_unwritable && name[0] == '.' && name.find(".tmp-") != std::string::npos)
        << "left in shards/: " << name;
  }
  EXPECT_GE(on_disk.size(), committed);
}

void ExpectResumesToReference(const fs::path& out, const std::string& run_prefix = "") {
  CommandResult resumed =
      RunCommand(run_prefix + IkeerBinary().string() + " " + RunArgs(Ref().job, out));
  ASSERT_TRUE(Finished(resumed)) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("pending 0"));
  EXPECT_THAT(NonShardFiles(out), ::testing::IsEmpty());
  EXPECT_TRUE(SameSamples(ReadAllSamples(out), Ref().samples));
  EXPECT_EQ(ReadLines(out / "manifest.jsonl"), Ref().manifest);
}

// A tmpfs of `size` mounted on `dir` for the test's lifetime.
class SmallDisk {
 public:
  SmallDisk(const fs::path& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir);
    const std::string options = "size=" + size + ",mode=0777";
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  bool Resize(const std::string& size) {
    const std::string options = "remount,size=" + size;
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, ("size=" + size).c_str()) == 0 ||
           RunCommand("mount -o " + options + " " + dir_.string()).exit_code == 0;
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string error_;
};

#define REQUIRE_ROOT() \
  if (::geteuid() != 0) GTEST_SKIP() << "needs root (mounts a tmpfs / runs as nobody)"

// ---- the output disk fills up mid-run ----------------------------------------------------

TEST(ResourceFaults, DiskFullMidRunStopsClearlyKeepsCommittedWorkAndResumesIdentically) {
  REQUIRE_ROOT();
  const Reference& ref = Ref();
  ScratchDir dir("faults-full");
  SmallDisk disk(dir / "disk", "3m");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here: " << disk.error();
  const fs::path out = dir / "disk" / "out";

  CommandResult full = RunIkeer(RunArgs(ref.job, out));
  ASSERT_FALSE(Finished(full)) << "3 MB should not hold the run's output:\n" << full.output;
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_THAT(full.output, HasSubstr("No space left on device")) << full.output;
  EXPECT_THAT(full.output, HasSubstr(out.string())) << "the message names the file";
  EXPECT_THAT(full.output, Not(HasSubstr("unexpected error"))) << full.output;
  ASSERT_NO_FATAL_FAILURE(ExpectCommittedIntact(out));
  EXPECT_GE(ReadAllSamples(out).size(), 1u) << "some shards fit before the disk filled";

  // A full disk is not the sequences' fault: none of them may have been recorded as failed.
  {
    curation::LedgerOptions options;
    options.read_only = true;
    curation::Ledger ledger(out / "ledger" / "task-000.sqlite", options);
    EXPECT_EQ(ledger.CountsByState()[curation::SequenceState::kFailed], 0);
  }

  ASSERT_TRUE(disk.Resize("256m")) << "cannot grow the tmpfs";
  ExpectResumesToReference(out);
}

// ---- the output folder turns read-only mid-run -------------------------------------------

// Runs `ikeer` as nobody (root would not be stopped by permissions).
std::string AsNobody() { return "setpriv --reuid=65534 --regid=65534 --clear-groups "; }

bool CanRunAsNobody() {
  return RunCommand(AsNobody() + IkeerBinary().string() + " --version").exit_code == 0;
}

TEST(ResourceFaults, OutputFolderTurnsReadOnlyMidRunStopsClearlyAndLosesNothingCommitted) {
  REQUIRE_ROOT();
  const Reference& ref = Ref();
  if (!CanRunAsNobody()) GTEST_SKIP() << "cannot run ikeer as nobody (setpriv, permissions)";
  ScratchDir dir("faults-ro");
  fs::permissions(dir.path(), fs::perms::all, fs::perm_options::add);
  const fs::path out = dir / "out";
  fs::create_directories(out);
  ASSERT_EQ(::chown(out.c_str(), 65534, 65534), 0);
  const fs::path log = dir / "run.log";

  // Start the run, wait for its first committed shard, then take write permission away from
  // every folder of the output (files already open stay writable, as on a real permission or
  // quota change; every new file fails).
  const std::string script = AsNobody() + IkeerBinary().string() + " " + RunArgs(ref.job, out) +
                             " > " + log.string() +
                             " 2>&1 & pid=$!\n"
                             "for i in $(seq 1 600); do\n"
                             "  if ls " +
                             out.string() +
                             "/shards/*.tar >/dev/null 2>&1; then break; fi\n"
                             "  kill -0 $pid 2>/dev/null || break; sleep 0.05\n"
                             "done\n"
                             "find " +
                             out.string() +
                             " -type d -exec chmod a-w {} +\n"
                             "wait $pid; echo \"exit=$?\"\n";
  CommandResult r = RunCommand(script);
  const std::string output = ReadTextFile(log);
  ASSERT_THAT(r.output, Not(HasSubstr("exit=0"))) << "the run finished before the change\n"
                                                  << output;
  EXPECT_THAT(r.output, HasSubstr("exit=1")) << output;
  EXPECT_THAT(output, HasSubstr("Permission denied")) << output;
  EXPECT_THAT(output, HasSubstr(out.string())) << "the message names the file\n" << output;
  EXPECT_THAT(output, Not(HasSubstr("unexpected error"))) << output;
  ASSERT_NO_FATAL_FAILURE(ExpectCommittedIntact(out, /*folder_unwritable=*/true));

  RunCommand("find " + out.string() + " -type d -exec chmod u+w {} +");
  ExpectResumesToReference(out, AsNobody());
}

// ---- an output folder that cannot be written at the start --------------------------------

TEST(ResourceFaults, UnwritableOutputFolderIsAConfigurationErrorBeforeAnyWork) {
  const Reference& ref = Ref();
  ScratchDir dir("faults-unwritable");
  // Under a regular file: no user can create it.
  WriteTextFile(dir / "file", "x");
  CommandResult r = RunIkeer(RunArgs(ref.job, dir / "file" / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("configuration error")) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--out")) << r.output;
  EXPECT_THAT(r.output, HasSubstr((dir / "file" / "out").string())) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Not a directory")) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("unexpected error"))) << r.output;

  if (::geteuid() != 0 || !CanRunAsNobody()) return;  // the permission case needs another user
  // A folder the user may not write in (root-owned, 0755), named by output.dir in the job.
  const fs::path locked = dir / "locked";
  fs::create_directories(locked);
  fs::permissions(dir.path(), fs::perms::all, fs::perm_options::add);
  fs::permissions(locked, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  for (const fs::path& out : {locked / "new", locked}) {
    CommandResult denied = RunCommand(AsNobody() + IkeerBinary().string() + " run " +
                                      ref.job.string() + " --set output.dir=" + out.string());
    EXPECT_EQ(denied.exit_code, 2) << denied.output;
    EXPECT_THAT(denied.output, HasSubstr("output.dir")) << denied.output;
    EXPECT_THAT(denied.output, HasSubstr(out.string())) << denied.output;
    EXPECT_THAT(denied.output, HasSubstr("Permission denied")) << denied.output;
    EXPECT_THAT(denied.output, Not(HasSubstr("unexpected error"))) << denied.output;
  }
  EXPECT_TRUE(fs::is_empty(locked));
}

// ---- a damaged ledger ----------------------------------------------------------------------

class DamagedLedger : public ::testing::TestWithParam<std::string> {};

TEST_P(DamagedLedger, IsRefusedWithHowToRecoverAndNeverRebuiltSilently) {
  const Reference& ref = Ref();
  ScratchDir dir("faults-ledger");
  const fs::path out = dir / "out";
  ASSERT_TRUE(Finished(RunIkeer(RunArgs(ref.job, out))));
  const SampleSet before = ReadAllSamples(out);
  ASSERT_TRUE(SameSamples(before, ref.samples));
  const fs::path ledger = out / "ledger" / "task-000.sqlite";
  ASSERT_FALSE(fs::exists(ledger.string() + "-wal") && fs::file_size(ledger.string() + "-wal"))
      << "a finished run leaves its ledger checkpointed";
  const auto size = fs::file_size(ledger);

  const std::string damage = GetParam();
  if (damage == "truncated_half") {
    fs::resize_file(ledger, size / 2);
  } else if (damage == "truncated_empty") {
    fs::resize_file(ledger, 0);
  } else if (damage == "deleted") {
    fs::remove(ledger);
  } else if (damage == "overwritten_page") {
    // Garbage over every page after the first (SQLite's default page is 4096 bytes): the
    // tables' b-trees. (Garbage confined to a page's free space would be no damage at all.)
    ASSERT_GT(size, 4096u);
    std::fstream f(ledger, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    const std::string junk(size - 4096, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  } else if (damage == "overwritten_header") {
    std::fstream f(ledger, std::ios::in | std::ios::out | std::ios::binary);
    f.write("not a ledger at all", 19);
  }

  for (int attempt = 0; attempt < 2; ++attempt) {  // refused every time, not just once
    CommandResult r = RunIkeer(RunArgs(ref.job, out));
    EXPECT_FALSE(Finished(r)) << r.output;
    EXPECT_THAT(r.output, HasSubstr(ledger.string())) << r.output;
    EXPECT_THAT(r.output, HasSubstr("--restart")) << r.output;
    EXPECT_THAT(r.output, Not(HasSubstr("unexpected error"))) << r.output;
    EXPECT_TRUE(SameSamples(ReadAllSamples(out), before)) << "committed shards were touched";
  }

  // The way out the message names.
  CommandResult restarted = RunIkeer(RunArgs(ref.job, out, "--restart"));
  ASSERT_TRUE(Finished(restarted)) << restarted.output;
  EXPECT_TRUE(SameSamples(ReadAllSamples(out), ref.samples));
  EXPECT_EQ(ReadLines(out / "manifest.jsonl"), ref.manifest);
}

INSTANTIATE_TEST_SUITE_P(Damage, DamagedLedger,
                         ::testing::Values("truncated_half", "truncated_empty", "deleted",
                                           "overwritten_page", "overwritten_header"));

}  // namespace
}  // namespace ikeer::testing
