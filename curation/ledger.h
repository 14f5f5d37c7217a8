// The run ledger: one SQLite file per task (`ledger-{task:03d}.sqlite`) recording what became of
// every sequence. It is the source of truth of a run — manifest.jsonl, rejected.jsonl and the
// stats are regenerated from it — and what makes a killed run resumable: a sequence is `kept`
// only once the shard holding it is durable (see curation/shard_writer.h for the protocol),
// and is otherwise still `pending` and processed again.
//
//   ikeer::curation::Ledger ledger(out / "ledger-003.sqlite");
//   ledger.RegisterPending({{"2_scott_0_1_1", "train"}, ...});   // idempotent
//   for (const std::string& id : ledger.Pending()) ...
//   ledger.CommitKept("train-003-00012.tar", {{"2_scott_0_1_1", manifest_row, 1800}, ...});
//   ledger.CommitRejected({"2_scott_0_2_2", SequenceState::kDropped, "human_plausibility",
//                          "foot_skate", "skate 0.31 m/s > 0.20", rejected_row, 1500});
//
// Durability: WAL journal with synchronous=FULL. Every commit is one fsync of the WAL, so what
// the ledger says happened has happened even after a power loss or a node crash, not just after
// a killed process (which NORMAL already survives). NORMAL would also stay consistent with the
// resume protocol (a lost commit only leaves an orphan shard, deleted on resume), but commits
// come once per shard or per rejected sequence — each worth seconds of IK — so the fsync is
// free in comparison and the simpler guarantee wins.
//
// Exclusivity: a read-write Ledger takes an exclusive advisory lock (flock) on `<path>.lock`
// for its lifetime, so a second runner on the same task fails at once with an Error naming the
// path instead of interleaving shards. Read-only ledgers (`ikeer status`) take no lock and may
// read while a run writes (WAL readers never block the writer; same host only — WAL needs
// shared memory, so do not read a live ledger over NFS from another machine).
//
// Thread-safety: not thread-safe. The runner makes every call from its single in-order commit
// path; calls must not overlap (which thread makes them does not matter). Overlapping calls are
// detected cheaply (an atomic flag) and throw Error rather than corrupting state; so does calling
// back into the ledger from a ForEachRow callback. Do not use a Ledger across fork(); open a new
// one in the child.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace ikeer::curation {

enum class SequenceState { kPending, kKept, kDropped, kFailed };

// "pending", "kept", "dropped", "failed" — the spelling stored in the ledger.
std::string_view ToString(SequenceState state);
// Inverse of ToString; throws Error naming `text` otherwise.
SequenceState ParseSequenceState(std::string_view text);

// A sequence to register: its id (the WebDataset key) and the split it belongs to.
struct PendingSequence {
  std::string id;
  std::string split;
};

// A kept sequence, committed together with the rest of its shard.
struct KeptSequence {
  std::string id;
  std::string row_json;  // its manifest.jsonl row
  int64_t frames = 0;
};

// A dropped (a filter said no) or failed (an Error was thrown) sequence.
struct RejectedSequence {
  std::string id;
  SequenceState state = SequenceState::kDropped;  // kDropped or kFailed
  std::string stage;                              // the stage that dropped it or threw
  std::string reason;                             // short machine-readable reason; required
  std::string message;                            // human-readable detail
  std::string row_json;                           // its rejected.jsonl row
  int64_t frames = 0;
};

// One row of the ledger, as stored. Text columns that are NULL read back as "".
struct LedgerRow {
  std::string id;
  SequenceState state = SequenceState::kPending;
  std::string split;
  std::string shard;  // kept only ("" when kept without samples)
  std::string stage;  // dropped/failed only
  std::string reason;
  std::string message;
  std::string row_json;
  int64_t frames = 0;
  std::string started_at;  // UTC ISO 8601 wall clock, for humans only (never in shards)
  std::string finished_at;
  int64_t attempts = 0;  // how many times processing started (MarkStarted)
};

struct ReasonCount {
  SequenceState state = SequenceState::kDropped;
  std::string stage;
  std::string reason;
  int64_t count = 0;
};

struct LedgerOptions {
  // Read-only: no lock, no schema creation, no writes; the file must already be a ledger.
  bool read_only = false;
  // How long a statement waits for a SQLite lock held by another connection before the Error.
  int busy_timeout_ms = 5000;
  // The task already has committed outputs (RunLayout::HasCommittedOutputs), so the ledger must
  // exist and hold its schema: a missing, empty or schema-less file is refused with an Error
  // saying how to recover instead of being created afresh — a new ledger would call every
  // sequence pending, delete the committed shards as orphans and redo the task in silence.
  bool expect_existing = false;
};

// What a damaged or missing ledger's Error tells the user to do (appended to those messages).
extern const char kLedgerRecoveryHint[];

class Ledger {
 public:
  // Layout version, stored as SQLite's user_version; bump it with any schema change.
  static constexpr int kSchemaVersion = 1;
  // SQLite application_id marking the file as an ikeer ledger ("IKLG").
  static constexpr int32_t kApplicationId = 0x494b4c47;

  // Opens `path`, creating the file and schema when absent (read-write). Throws Error naming
  // the path when the file is not a database or is corrupt (truncated, overwritten: SQLite's
  // quick_check runs at every open), is another application's database, has a different schema
  // version, or is locked by another run; damage is never repaired or rebuilt silently, and the
  // message says how to recover (kLedgerRecoveryHint).
  explicit Ledger(std::filesystem::path path, LedgerOptions options = {});
  ~Ledger();
  Ledger(const Ledger&) = delete;
  Ledger& operator=(const Ledger&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // Inserts the sequences not registered yet as pending (existing rows, whatever their state
  // or split, are left alone), in one transaction. Returns how many were new.
  int64_t RegisterPending(const std::vector<PendingSequence>& sequences);
  // Records that processing of these pending sequences starts: attempts += 1 and started_at =
  // now, in one transaction. A sequence whose attempts keep growing is crashing the runner.
  void MarkStarted(const std::vector<std::string>& ids);
  // Marks every row kept in `shard`, all or nothing. Each id must be registered and pending;
  // otherwise nothing is written and Error names the id and its state. An empty `shard` means
  // kept without samples (a job that writes no shards); it is stored as '' and never listed by
  // KeptShards().
  void CommitKept(const std::string& shard, const std::vector<KeptSequence>& rows);
  // Marks one pending sequence dropped or failed.
  void CommitRejected(const RejectedSequence& row);
  // Turns every failed sequence back to pending (a retry after a fix). Returns how many.
  int64_t RequeueFailed();

  // nullopt when `id` is not registered.
  std::optional<SequenceState> StateOf(const std::string& id) const;
  std::optional<LedgerRow> Find(const std::string& id) const;
  // Pending ids in id order (byte order).
  std::vector<std::string> Pending() const;
  // Every state, zeros included.
  std::map<SequenceState, int64_t> CountsByState() const;
  // Dropped and failed counts per (state, stage, reason), ordered by those.
  std::vector<ReasonCount> CountsByReason() const;
  // Names of the shards holding kept sequences (non-empty names only).
  std::set<std::string> KeptShards() const;
  // Calls `fn` for each row in id order (byte order), optionally only rows in `state`.
  void ForEachRow(const std::function<void(const LedgerRow&)>& fn,
                  std::optional<SequenceState> state = std::nullopt) const;

  std::optional<std::string> GetMeta(const std::string& key) const;
  void SetMeta(const std::string& key, const std::string& value);

 private:
  class UseGuard;
  void OpenDatabase();
  void CheckOrCreateSchema();
  void Exec(const char* sql, const char* what) const;

  std::filesystem::path path_;
  LedgerOptions options_;
  sqlite3* db_ = nullptr;
  int lock_fd_ = -1;
  mutable std::atomic<bool> in_use_{false};
};

}  // namespace ikeer::curation
