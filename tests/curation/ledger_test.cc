// curation/ledger: Python's sqlite3 module is the independent reader of what was stored; crash
// atomicity is checked by SIGKILLing a forked committer and inspecting the file it left.
#include "curation/ledger.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"

namespace ikeer::curation {

// Readable gtest failure messages (found by ADL, so it lives in the type's namespace).
void PrintTo(SequenceState state, std::ostream* os) { *os << ToString(state); }

namespace {

using ikeer::testing::ErrorOf;

using ikeer::testing::RunPython;
using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;

std::string Id(int i) {
  char id[32];
  std::snprintf(id, sizeof(id), "seq-%05d", i);
  return id;
}

// Runs SQL through Python's sqlite3 (not our wrapper) and returns stdout.
std::string PythonSql(const std::filesystem::path& db, const std::string& sql) {
  const std::string script = R"py(
import sys, sqlite3
con = sqlite3.connect(sys.argv[1])
for row in con.execute(sys.argv[2]):
    print("|".join(str(v) for v in row))
con.commit()
con.close()
)py";
  const auto r = RunPython(script, "'" + db.string() + "' \"" + sql + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}

TEST(LedgerTest, StatesSurviveReopenAndReadBackThroughPythonSqlite) {
  ScratchDir dir("ledger-reopen");
  const auto path = dir / "ledger-003.sqlite";
  {
    Ledger ledger(path);
    EXPECT_EQ(ledger.RegisterPending({{"b", "train"},
                                      {"a", "train"},
                                      {"c", "val"},
                                      {"e", "train"},
                                      {"d", "test"},
                                      {"f", "train"}}),
              6);
    ledger.MarkStarted({"a", "b", "c", "d", "e"});
    ledger.CommitKept("train-003-00000.tar", {{"b", "{\"id\":\"b\"}", 120}, {"a", "", 30}});
    ledger.CommitRejected({"c", SequenceState::kDropped, "human_plausibility", "foot_skate",
                           "skate 0.31 m/s > 0.20", "{\"id\":\"c\"}", 77});
    ledger.CommitRejected({"e", SequenceState::kDropped, "human_plausibility", "foot_skate",
                           "skate 0.5 m/s", "{}", 10});
    ledger.CommitRejected({"d", SequenceState::kFailed, "ik_init", "error",
                           "ikeer::Error: joint limit table missing", "{}", 0});
    ledger.SetMeta("config_hash", "abc123");
    ledger.SetMeta("config_hash", "def456");  // overwrite
  }
  Ledger ledger(path);
  EXPECT_EQ(ledger.StateOf("a"), SequenceState::kKept);
  EXPECT_EQ(ledger.StateOf("c"), SequenceState::kDropped);
  EXPECT_EQ(ledger.StateOf("d"), SequenceState::kFailed);
  EXPECT_EQ(ledger.StateOf("f"), SequenceState::kPending);
  EXPECT_FALSE(ledger.StateOf("zzz").has_value());
  EXPECT_EQ(ledger.Pending(), std::vector<std::string>{"f"});
  EXPECT_EQ(ledger.GetMeta("config_hash"), "def456");
  EXPECT_FALSE(ledger.GetMeta("nope").has_value());
  EXPECT_EQ(ledger.KeptShards(), std::set<std::string>{"train-003-00000.tar"});

  const auto b = ledger.Find("b");
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->split, "train");
  EXPECT_EQ(b->shard, "train-003-00000.tar");
  EXPECT_EQ(b->row_json, "{\"id\":\"b\"}");
  EXPECT_EQ(b->frames, 120);
  EXPECT_EQ(b->attempts, 1);
  EXPECT_EQ(b->started_at.size(), 24u) << b->started_at;  // 2024-06-11T10:00:00.000Z
  EXPECT_EQ(b->finished_at.back(), 'Z');
  const auto c = ledger.Find("c");
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->stage, "human_plausibility");
  EXPECT_EQ(c->reason, "foot_skate");
  EXPECT_EQ(c->message, "skate 0.31 m/s > 0.20");
  EXPECT_EQ(c->shard, "");
  const auto f = ledger.Find("f");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->attempts, 0);
  EXPECT_EQ(f->started_at, "");

  const auto counts = ledger.CountsByState();
  EXPECT_EQ(counts.at(SequenceState::kPending), 1);
  EXPECT_EQ(counts.at(SequenceState::kKept), 2);
  EXPECT_EQ(counts.at(SequenceState::kDropped), 2);
  EXPECT_EQ(counts.at(SequenceState::kFailed), 1);
  const auto reasons = ledger.CountsByReason();
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_EQ(reasons[0].state, SequenceState::kDropped);
  EXPECT_EQ(reasons[0].stage, "human_plausibility");
  EXPECT_EQ(reasons[0].reason, "foot_skate");
  EXPECT_EQ(reasons[0].count, 2);
  EXPECT_EQ(reasons[1].state, SequenceState::kFailed);
  EXPECT_EQ(reasons[1].count, 1);

  std::vector<std::string> order, kept;
  ledger.ForEachRow([&](const LedgerRow& row) { order.push_back(row.id); });
  ledger.ForEachRow([&](const LedgerRow& row) { kept.push_back(row.id); }, SequenceState::kKept);
  EXPECT_EQ(order, (std::vector<std::string>{"a", "b", "c", "d", "e", "f"}));
  EXPECT_EQ(kept, (std::vector<std::string>{"a", "b"}));

  // An independent reader sees the same thing, in WAL mode with the versioned schema.
  EXPECT_EQ(
      PythonSql(path, "SELECT id, state, ifnull(shard, '-'), frames FROM sequences ORDER BY id"),
      "a|kept|train-003-00000.tar|30\nb|kept|train-003-00000.tar|120\nc|dropped|-|77\n"
      "d|failed|-|0\ne|dropped|-|10\nf|pending|-|None\n");
  EXPECT_EQ(PythonSql(path, "PRAGMA journal_mode"), "wal\n");
  EXPECT_EQ(PythonSql(path, "PRAGMA user_version"), std::to_string(Ledger::kSchemaVersion) + "\n");
}

TEST(LedgerTest, RegisterPendingIsIdempotentAndKeepsExistingRows) {
  ScratchDir dir("ledger-register");
  Ledger ledger(dir / "l.sqlite");
  EXPECT_EQ(ledger.RegisterPending({{"x", "train"}, {"y", "train"}}), 2);
  ledger.CommitKept("train-000-00000.tar", {{"x", "{}", 1}});
  EXPECT_EQ(ledger.RegisterPending({{"x", "val"}, {"y", "val"}, {"z", "val"}}), 1);
  EXPECT_EQ(ledger.StateOf("x"), SequenceState::kKept);
  EXPECT_EQ(ledger.Find("y")->split, "train");
  EXPECT_EQ(ledger.Pending(), (std::vector<std::string>{"y", "z"}));
  EXPECT_EQ(ledger.RegisterPending({}), 0);
}

TEST(LedgerTest, CommitKeptIsAllOrNothing) {
  ScratchDir dir("ledger-atomic");
  Ledger ledger(dir / "l.sqlite");
  ledger.RegisterPending({{"a", "train"}, {"b", "train"}, {"c", "train"}, {"d", "train"}});
  ledger.CommitRejected({"c", SequenceState::kDropped, "stage", "reason", "", "", 0});
  // "c" is already dropped: the whole shard is refused and "a", "b" stay pending.
  const std::string error = ErrorOf([&] {
    ledger.CommitKept("train-000-00004.tar", {{"a", "{}", 1}, {"b", "{}", 1}, {"c", "{}", 1}});
  });
  EXPECT_NE(error.find("'c' is dropped"), std::string::npos) << error;
  EXPECT_NE(error.find((dir / "l.sqlite").string()), std::string::npos) << error;
  EXPECT_EQ(ledger.StateOf("a"), SequenceState::kPending);
  EXPECT_EQ(ledger.StateOf("b"), SequenceState::kPending);
  EXPECT_TRUE(ledger.KeptShards().empty());
  // An unregistered id, and the same id twice in one shard, are refused the same way.
  EXPECT_NE(ErrorOf([&] {
              ledger.CommitKept("s.tar", {{"a", "", 0}, {"nope", "", 0}});
            }).find("'nope' is not registered"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ledger.CommitKept("s.tar", {{"a", "", 0}, {"a", "", 0}});
            }).find("'a' is kept"),
            std::string::npos);
  EXPECT_EQ(ledger.StateOf("a"), SequenceState::kPending);
  // Committing twice (a duplicate after a resume bug) is refused too.
  ledger.CommitKept("train-000-00005.tar", {{"a", "", 0}});
  EXPECT_NE(ErrorOf([&] {
              ledger.CommitKept("train-000-00006.tar", {{"a", "", 0}});
            }).find("in shard train-000-00005.tar"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ledger.CommitRejected({"a", SequenceState::kFailed, "s", "r", "", "", 0});
            }).find("'a' is kept"),
            std::string::npos);
  EXPECT_THROW(ledger.CommitRejected({"b", SequenceState::kKept, "s", "r", "", "", 0}), Error);
  EXPECT_THROW(ledger.CommitRejected({"b", SequenceState::kDropped, "s", "", "", "", 0}), Error);
  EXPECT_THROW(ledger.CommitKept("x.tar", {}), Error);
  EXPECT_THROW(ledger.MarkStarted({"a"}), Error);  // kept, not pending
  EXPECT_EQ(ledger.StateOf("b"), SequenceState::kPending);
}

TEST(LedgerTest, KeptWithoutSamplesHasNoShard) {
  ScratchDir dir("ledger-no-shard");
  Ledger ledger(dir / "l.sqlite");
  ledger.RegisterPending({{"a", "train"}, {"b", "train"}});
  ledger.CommitKept("", {{"a", "{}", 5}});  // a job that writes no samples
  ledger.CommitKept("train-000-00000.tar", {{"b", "{}", 5}});
  EXPECT_EQ(ledger.StateOf("a"), SequenceState::kKept);
  EXPECT_EQ(ledger.Find("a")->shard, "");
  EXPECT_EQ(ledger.KeptShards(), std::set<std::string>{"train-000-00000.tar"});
  EXPECT_EQ(ledger.CountsByState().at(SequenceState::kKept), 2);
}

TEST(LedgerTest, MarkStartedCountsAttemptsAndRequeueFailedRetries) {
  ScratchDir dir("ledger-attempts");
  Ledger ledger(dir / "l.sqlite");
  ledger.RegisterPending({{"a", "train"}, {"b", "train"}});
  ledger.MarkStarted({"a", "b"});
  ledger.MarkStarted({"a"});  // the process died and "a" is started again
  ledger.CommitRejected({"a", SequenceState::kFailed, "ik_init", "error", "boom", "{}", 0});
  EXPECT_EQ(ledger.Find("a")->attempts, 2);
  EXPECT_EQ(ledger.Find("b")->attempts, 1);
  EXPECT_EQ(ledger.RequeueFailed(), 1);
  const auto a = ledger.Find("a");
  EXPECT_EQ(a->state, SequenceState::kPending);
  EXPECT_EQ(a->reason, "");
  EXPECT_EQ(a->attempts, 2);
  EXPECT_EQ(ledger.Pending(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(ledger.RequeueFailed(), 0);
}

// The child commits shards of kBatch rows, in id order, as fast as it can, until killed.
constexpr int kIds = 4000;
constexpr int kBatch = 10;
std::string RowJson(int i) {
  return "{\"id\": \"" + Id(i) + "\", \"pad\": \"" + std::string(1500, 'p') + "\"}";
}
std::string ShardOf(int i) { return "train-000-" + std::to_string(i / kBatch) + ".tar"; }

void CommitUntilKilled(const std::filesystem::path& path, int started_fd) {
  try {
    Ledger ledger(path);
    const std::vector<std::string> pending = ledger.Pending();
    bool signalled = false;
    for (size_t start = 0; start < pending.size(); start += kBatch) {
      std::vector<KeptSequence> rows;
      const int first = std::stoi(pending[start].substr(4));
      for (size_t k = start; k < std::min(pending.size(), start + kBatch); ++k) {
        const int i = std::stoi(pending[k].substr(4));
        rows.push_back({pending[k], RowJson(i), i});
      }
      ledger.CommitKept(ShardOf(first), rows);
      if (!signalled) {
        const char byte = 1;
        if (::write(started_fd, &byte, 1) != 1) ::_exit(4);
        signalled = true;
      }
    }
  } catch (...) {
    ::_exit(3);
  }
  ::_exit(0);
}

// What a consistent ledger looks like after any crash: every shard complete or absent, kept
// shards a prefix of the commit order, rows intact. Returns the number of kept rows.
int CheckConsistent(const std::filesystem::path& path) {
  Ledger ledger(path);  // opening runs SQLite's quick_check
  std::map<std::string, int> rows_per_shard;
  int kept = 0, pending = 0;
  int first_pending = -1;
  ledger.ForEachRow([&](const LedgerRow& row) {
    const int i = std::stoi(row.id.substr(4));
    if (row.state == SequenceState::kKept) {
      EXPECT_EQ(first_pending, -1) << "kept " << row.id << " after pending " << first_pending;
      EXPECT_EQ(row.shard, ShardOf(i));
      EXPECT_EQ(row.row_json, RowJson(i)) << row.id;
      EXPECT_EQ(row.frames, i);
      ++rows_per_shard[row.shard];
      ++kept;
    } else {
      EXPECT_EQ(row.state, SequenceState::kPending) << row.id;
      if (first_pending < 0) first_pending = i;
      ++pending;
    }
  });
  for (const auto& [shard, n] : rows_per_shard) EXPECT_EQ(n, kBatch) << shard;
  EXPECT_EQ(kept + pending, kIds);
  return kept;
}

TEST(LedgerTest, CommitKeptIsAtomicUnderSigkill) {
  ScratchDir dir("ledger-sigkill");
  const auto path = dir / "ledger-000.sqlite";
  {
    Ledger ledger(path);
    std::vector<PendingSequence> all;
    for (int i = 0; i < kIds; ++i) all.push_back({Id(i), "train"});
    ledger.RegisterPending(all);
  }
  int previous = 0;
  int interrupted = 0;
  for (const int delay_us : {3000, 11000, 23000, 40000}) {
    int pipe_fds[2];
    ASSERT_EQ(::pipe(pipe_fds), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(pipe_fds[0]);
      CommitUntilKilled(path, pipe_fds[1]);
    }
    ::close(pipe_fds[1]);
    char byte = 0;
    const bool started = ::read(pipe_fds[0], &byte, 1) == 1;  // first commit done
    ::close(pipe_fds[0]);
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    ::kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(started || WIFSIGNALED(status)) << "child failed early, status " << status;
    if (WIFEXITED(status)) {
      ASSERT_EQ(WEXITSTATUS(status), 0);
    }
    const int kept = CheckConsistent(path);
    if (HasFailure()) return;
    EXPECT_GE(kept, previous);  // committed shards are never lost
    if (WIFSIGNALED(status) && kept < kIds) ++interrupted;
    previous = kept;
  }
  // The test only means something if the kills landed mid-run.
  EXPECT_GE(interrupted, 1);
  EXPECT_EQ(PythonSql(path, "PRAGMA integrity_check"), "ok\n");
}

TEST(LedgerTest, SecondWriterIsRefusedButReadersMayWatch) {
  ScratchDir dir("ledger-lock");
  const auto path = dir / "ledger-007.sqlite";
  Ledger writer(path);
  writer.RegisterPending({{"a", "train"}});
  const std::string error = ErrorOf([&] { Ledger second(path); });
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("locked by another process"), std::string::npos) << error;
  LedgerOptions read_only;
  read_only.read_only = true;
  Ledger reader(path, read_only);
  EXPECT_EQ(reader.StateOf("a"), SequenceState::kPending);
  writer.CommitKept("train-007-00000.tar", {{"a", "{}", 1}});
  EXPECT_EQ(reader.StateOf("a"), SequenceState::kKept);  // sees the commit while open
  EXPECT_THROW(reader.SetMeta("k", "v"), Error);
  EXPECT_NE(ErrorOf([&] { Ledger missing(dir / "missing.sqlite", read_only); }).find("missing"),
            std::string::npos);
}

TEST(LedgerTest, ABusyDatabaseGivesAnErrorNamingThePath) {
  ScratchDir dir("ledger-busy");
  const auto path = dir / "l.sqlite";
  { Ledger create(path); }
  // Another connection (not a Ledger, so no lock file) holds the write lock.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  LedgerOptions options;
  options.busy_timeout_ms = 50;
  Ledger ledger(path, options);
  const std::string error = ErrorOf([&] { ledger.RegisterPending({{"a", "train"}}); });
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("lock"), std::string::npos) << error;
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  EXPECT_EQ(ledger.RegisterPending({{"a", "train"}}), 1);
}

TEST(LedgerTest, RefusesOtherSchemaVersionsForeignDatabasesAndGarbage) {
  ScratchDir dir("ledger-schema");
  const auto path = dir / "l.sqlite";
  { Ledger create(path); }
  PythonSql(path, "PRAGMA user_version = 99");
  std::string error = ErrorOf([&] { Ledger again(path); });
  EXPECT_NE(error.find("schema version 99"), std::string::npos) << error;
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;

  const auto foreign = dir / "foreign.sqlite";
  PythonSql(foreign, "CREATE TABLE t (x)");
  error = ErrorOf([&] { Ledger l(foreign); });
  EXPECT_NE(error.find("not an ikeer ledger"), std::string::npos) << error;
  PythonSql(foreign, "PRAGMA application_id = 42");
  error = ErrorOf([&] { Ledger l(foreign); });
  EXPECT_NE(error.find("application_id 0x0000002a"), std::string::npos) << error;

  const auto garbage = dir / "garbage.sqlite";
  WriteTextFile(garbage, std::string(5000, 'x'));
  error = ErrorOf([&] { Ledger l(garbage); });
  EXPECT_NE(error.find(garbage.string()), std::string::npos) << error;
  EXPECT_NE(error.find("not an intact SQLite database"), std::string::npos) << error;
}

TEST(LedgerTest, DetectsCorruptPages) {
  ScratchDir dir("ledger-corrupt");
  const auto path = dir / "l.sqlite";
  {
    Ledger ledger(path);
    std::vector<PendingSequence> all;
    for (int i = 0; i < 3000; ++i) all.push_back({Id(i) + std::string(200, 'x'), "train"});
    ledger.RegisterPending(all);
  }  // closing checkpoints the WAL into the main file
  ASSERT_GT(std::filesystem::file_size(path), 20000u);
  // Scribble over b-tree pages (not the header page) with seeded noise.
  std::string bytes = ikeer::testing::ReadTextFile(path);
  std::mt19937_64 rng(7);
  for (size_t i = 4096 * 2; i < 4096 * 4; ++i) bytes[i] = static_cast<char>(rng() & 0xff);
  WriteTextFile(path, bytes);
  const std::string error = ErrorOf([&] {
    Ledger ledger(path);
    ledger.Pending();
  });
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("corrupt"), std::string::npos) << error;
}

TEST(LedgerTest, OverlappingCallsAreDetected) {
  ScratchDir dir("ledger-reentrant");
  Ledger ledger(dir / "l.sqlite");
  ledger.RegisterPending({{"a", "train"}, {"b", "train"}});
  const std::string error =
      ErrorOf([&] { ledger.ForEachRow([&](const LedgerRow& row) { ledger.StateOf(row.id); }); });
  EXPECT_NE(error.find("not thread-safe"), std::string::npos) << error;
  // The guard is released afterwards.
  EXPECT_EQ(ledger.Pending().size(), 2u);
}

TEST(LedgerTest, StateNamesRoundTrip) {
  for (const SequenceState s : {SequenceState::kPending, SequenceState::kKept,
                                SequenceState::kDropped, SequenceState::kFailed}) {
    EXPECT_EQ(ParseSequenceState(ToString(s)), s);
  }
  EXPECT_THROW(ParseSequenceState("done"), Error);
}

}  // namespace
}  // namespace ikeer::curation
