// The ledger (~580 lines; one concept): the SQLite schema and every transaction on it, which
// must agree on the states and the meta keys.
#include "curation/ledger.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include "io/error.h"

namespace ikeer::curation {

const char kLedgerRecoveryHint[] =
    "; the ledger is the record of what this task committed and ikeer does not rebuild it "
    "silently. To recover: restore the file from a backup and run again, or run again with "
    "--restart to redo this task from scratch (its shards in OUT/shards are discarded and "
    "rewritten; the result is byte-identical)";

namespace {

// Wall clock for humans, computed by SQLite so every timestamp has the same format.
constexpr char kNow[] = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

constexpr const char* kCreateSchema = R"sql(
CREATE TABLE meta (
  key   TEXT PRIMARY KEY NOT NULL,
  value TEXT NOT NULL
) WITHOUT ROWID;
CREATE TABLE sequences (
  id          TEXT PRIMARY KEY NOT NULL,
  state       TEXT NOT NULL DEFAULT 'pending'
                CHECK (state IN ('pending', 'kept', 'dropped', 'failed')),
  split       TEXT NOT NULL,
  shard       TEXT,
  stage       TEXT,
  reason      TEXT,
  message     TEXT,
  row_json    TEXT,
  frames      INTEGER,
  started_at  TEXT,
  finished_at TEXT,
  attempts    INTEGER NOT NULL DEFAULT 0,
  CHECK ((state = 'kept') = (shard IS NOT NULL)),
  CHECK (state NOT IN ('dropped', 'failed') OR reason IS NOT NULL)
) WITHOUT ROWID;
CREATE INDEX sequences_by_state ON sequences (state);
)sql";

constexpr const char* kRowColumns =
    "id, state, split, shard, stage, reason, message, row_json, frames, started_at, "
    "finished_at, attempts";

[[noreturn]] void ThrowSqlite(sqlite3* db, int rc, const std::string& path,
                              const std::string& what) {
  std::string message = "ledger " + path + ": " + what + ": " +
                        (db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc)) + " (" +
                        sqlite3_errstr(rc) + ")";
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      message += "; another connection holds the database lock (another ikeer process?)";
      break;
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      message += "; the file is not an intact SQLite database (corrupt or not a ledger)";
      message += kLedgerRecoveryHint;
      break;
    case SQLITE_FULL:
      message += "; No space left on device (free space and run again: the run resumes)";
      break;
    case SQLITE_READONLY:
      message += "; the output folder is not writable";
      break;
    default:
      break;
  }
  throw Error(message);
}

// A prepared statement that finalizes itself; errors name the ledger path and the operation.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, std::string path, std::string what)
      : db_(db), path_(std::move(path)), what_(std::move(what)) {
    const int rc = sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt_, nullptr);
    if (rc != SQLITE_OK) ThrowSqlite(db_, rc, path_, what_);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int index, std::string_view text) {
    Checked(
        sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
    return *this;
  }
  // NULL for an empty string, so optional text columns stay NULL rather than ''.
  Statement& BindOrNull(int index, std::string_view text) {
    if (text.empty()) {
      Checked(sqlite3_bind_null(stmt_, index));
      return *this;
    }
    return Bind(index, text);
  }
  Statement& Bind(int index, int64_t value) {
    Checked(sqlite3_bind_int64(stmt_, index, value));
    return *this;
  }

  // True while there is a row to read.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    ThrowSqlite(db_, rc, path_, what_);
  }
  // Steps a statement that returns no rows.
  void Run() {
    if (Step()) throw Error("ledger " + path_ + ": " + what_ + ": unexpected result row");
  }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  std::string Text(int column) const {
    const auto* text = static_cast<const char*>(sqlite3_column_blob(stmt_, column));
    if (text == nullptr) return "";
    return std::string(text, static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
  }
  int64_t Int(int column) const { return sqlite3_column_int64(stmt_, column); }

 private:
  void Checked(int rc) {
    if (rc != SQLITE_OK) ThrowSqlite(db_, rc, path_, what_);
  }

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
  std::string what_;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back when left without Commit() (an Error mid-way).
// IMMEDIATE takes the write lock up front, so a locked database fails before any work.
class Transaction {
 public:
  Transaction(sqlite3* db, std::string path, std::string what)
      : db_(db), path_(std::move(path)), what_(std::move(what)) {
    Exec("BEGIN IMMEDIATE");
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit() {
    Exec("COMMIT");
    done_ = true;
  }

 private:
  void Exec(const char* sql) {
    const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK) ThrowSqlite(db_, rc, path_, what_ + " (" + sql + ")");
  }

  sqlite3* db_;
  std::string path_;
  std::string what_;
  bool done_ = false;
};

LedgerRow ReadRow(const Statement& s) {
  LedgerRow row;
  row.id = s.Text(0);
  row.state = ParseSequenceState(s.Text(1));
  row.split = s.Text(2);
  row.shard = s.Text(3);
  row.stage = s.Text(4);
  row.reason = s.Text(5);
  row.message = s.Text(6);
  row.row_json = s.Text(7);
  row.frames = s.Int(8);
  row.started_at = s.Text(9);
  row.finished_at = s.Text(10);
  row.attempts = s.Int(11);
  return row;
}

}  // namespace

std::string_view ToString(SequenceState state) {
  switch (state) {
    case SequenceState::kPending:
      return "pending";
    case SequenceState::kKept:
      return "kept";
    case SequenceState::kDropped:
      return "dropped";
    case SequenceState::kFailed:
      return "failed";
  }
  return "?";
}

SequenceState ParseSequenceState(std::string_view text) {
  for (const SequenceState s : {SequenceState::kPending, SequenceState::kKept,
                                SequenceState::kDropped, SequenceState::kFailed}) {
    if (text == ToString(s)) return s;
  }
  throw Error("unknown sequence state '" + std::string(text) +
              "' (expected pending, kept, dropped or failed)");
}

// Detects overlapping calls: the Ledger is not thread-safe and says so; this makes a misuse
// loud instead of a SQLite misuse error or silent interleaving.
class Ledger::UseGuard {
 public:
  explicit UseGuard(const Ledger& ledger) : ledger_(ledger) {
    if (ledger_.in_use_.exchange(true, std::memory_order_acquire)) {
      throw Error("ledger " + ledger_.path_.string() +
                  ": called while another call is in progress (from another thread, or from "
                  "inside a ForEachRow callback); the Ledger is not thread-safe");
    }
  }
  ~UseGuard() { ledger_.in_use_.store(false, std::memory_order_release); }
  UseGuard(const UseGuard&) = delete;
  UseGuard& operator=(const UseGuard&) = delete;

 private:
  const Ledger& ledger_;
};

Ledger::Ledger(std::filesystem::path path, LedgerOptions options)
    : path_(std::move(path)), options_(options) {
  try {
    OpenDatabase();
  } catch (...) {
    if (db_ != nullptr) sqlite3_close_v2(db_);
    if (lock_fd_ >= 0) ::close(lock_fd_);
    throw;
  }
}

Ledger::~Ledger() {
  if (db_ != nullptr) sqlite3_close_v2(db_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void Ledger::OpenDatabase() {
  const std::string path = path_.string();
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (options_.read_only) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path_, ec)) {
      throw Error("ledger " + path + ": no such ledger file");
    }
    flags = SQLITE_OPEN_READONLY;
  } else {
    // A separate lock file: flock on the database file itself would share a descriptor-level
    // lifetime with SQLite's own POSIX locks on it, which closing our descriptor would drop.
    const std::string lock_path = path + ".lock";
    lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd_ < 0) {
      throw Error("ledger " + path + ": cannot create lock file " + lock_path + ": " +
                  std::strerror(errno));
    }
    if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      const int saved = errno;
      if (saved == EWOULDBLOCK) {
        throw Error("ledger " + path + ": locked by another process (" + lock_path +
                    " is held); is another `ikeer run` of this task still running?");
      }
      throw Error("ledger " + path + ": cannot lock " + lock_path + ": " + std::strerror(saved));
    }
  }
  if (options_.expect_existing) {
    std::error_code ec;
    const bool exists = std::filesystem::is_regular_file(path_, ec);
    const auto size = exists ? std::filesystem::file_size(path_, ec) : 0;
    if (!exists || size == 0) {
      throw Error("ledger " + path + ": " +
                  (exists ? "is empty (0 bytes: truncated?)" : "is missing") +
                  ", but this task already has committed outputs (shards or listings)" +
                  kLedgerRecoveryHint);
    }
  }
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) ThrowSqlite(db_, rc, path, "cannot open");
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, options_.busy_timeout_ms);

  CheckOrCreateSchema();
  if (!options_.read_only) {
    Statement wal(db_, "PRAGMA journal_mode = WAL", path, "enabling WAL");
    const std::string mode = wal.Step() ? wal.Text(0) : "";
    if (mode != "wal") {
      throw Error("ledger " + path + ": the filesystem does not support WAL mode (journal mode '" +
                  mode + "'); put the output folder on a local filesystem");
    }
    Exec("PRAGMA synchronous = FULL", "setting synchronous=FULL");
  }
  // Cheap for a ledger (thousands of rows) and turns later mysterious failures into one clear
  // Error at open.
  Statement check(db_, "PRAGMA quick_check", path, "integrity check");
  std::string problems;
  while (check.Step()) {
    const std::string line = check.Text(0);
    if (line != "ok") problems += (problems.empty() ? "" : "; ") + line;
  }
  if (!problems.empty()) {
    throw Error("ledger " + path + ": corrupt database: " + problems + kLedgerRecoveryHint);
  }
}

void Ledger::CheckOrCreateSchema() {
  const std::string path = path_.string();
  auto pragma_int = [&](const char* sql) {
    Statement s(db_, sql, path, "reading the schema version");
    return s.Step() ? s.Int(0) : int64_t{0};
  };
  const int64_t application_id = pragma_int("PRAGMA application_id");
  const int64_t version = pragma_int("PRAGMA user_version");
  if (application_id == 0 && version == 0) {
    Statement count(db_, "SELECT count(*) FROM sqlite_master", path, "reading the schema");
    const int64_t objects = count.Step() ? count.Int(0) : 0;
    if (objects != 0) {
      throw Error("ledger " + path +
                  ": is a SQLite database of another application, not an ikeer ledger");
    }
    if (options_.read_only) throw Error("ledger " + path + ": empty file, not a ledger");
    if (options_.expect_existing) {
      throw Error("ledger " + path +
                  ": holds no ledger tables, but this task already has committed outputs" +
                  kLedgerRecoveryHint);
    }
    Transaction txn(db_, path, "creating the schema");
    Exec(kCreateSchema, "creating the schema");
    Exec(("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str(),
         "creating the schema");
    Exec(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str(),
         "creating the schema");
    txn.Commit();
    return;
  }
  if (application_id != kApplicationId) {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "0x%08x", static_cast<unsigned>(application_id));
    throw Error("ledger " + path + ": not an ikeer ledger (SQLite application_id " + hex + ")");
  }
  if (version != kSchemaVersion) {
    throw Error("ledger " + path + ": schema version " + std::to_string(version) +
                ", but this ikeer reads version " + std::to_string(kSchemaVersion) +
                " (written by a different ikeer release; finish or restart the run with it)");
  }
}

void Ledger::Exec(const char* sql, const char* what) const {
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) ThrowSqlite(db_, rc, path_.string(), what);
}

int64_t Ledger::RegisterPending(const std::vector<PendingSequence>& sequences) {
  UseGuard guard(*this);
  const std::string path = path_.string();
  Transaction txn(db_, path, "RegisterPending");
  Statement insert(db_,
                   "INSERT OR IGNORE INTO sequences (id, state, split) VALUES (?1, 'pending', ?2)",
                   path, "RegisterPending");
  int64_t added = 0;
  for (const PendingSequence& s : sequences) {
    if (s.id.empty()) throw Error("ledger " + path + ": RegisterPending: empty sequence id");
    insert.Bind(1, s.id).Bind(2, s.split).Run();
    added += sqlite3_changes(db_);
    insert.Reset();
  }
  txn.Commit();
  return added;
}

namespace {

// Why `id` cannot move out of pending, for the Error of a refused commit.
std::string DescribeNotPending(sqlite3* db, const std::string& path, const std::string& id) {
  Statement s(db, "SELECT state, shard FROM sequences WHERE id = ?1", path, "reading state");
  s.Bind(1, id);
  if (!s.Step()) return "'" + id + "' is not registered";
  std::string text = "'" + id + "' is " + s.Text(0) + ", not pending";
  if (!s.Text(1).empty()) text += " (in shard " + s.Text(1) + ")";
  return text;
}

}  // namespace

void Ledger::MarkStarted(const std::vector<std::string>& ids) {
  UseGuard guard(*this);
  const std::string path = path_.string();
  Transaction txn(db_, path, "MarkStarted");
  Statement update(db_,
                   std::string("UPDATE sequences SET attempts = attempts + 1, started_at = ") +
                       kNow + " WHERE id = ?1 AND state = 'pending'",
                   path, "MarkStarted");
  for (const std::string& id : ids) {
    update.Bind(1, id).Run();
    if (sqlite3_changes(db_) != 1) {
      throw Error("ledger " + path + ": MarkStarted: " + DescribeNotPending(db_, path, id));
    }
    update.Reset();
  }
  txn.Commit();
}

void Ledger::CommitKept(const std::string& shard, const std::vector<KeptSequence>& rows) {
  UseGuard guard(*this);
  const std::string path = path_.string();
  if (rows.empty()) throw Error("ledger " + path + ": CommitKept(" + shard + ") with no rows");
  Transaction txn(db_, path, "CommitKept(" + shard + ")");
  Statement update(db_,
                   std::string("UPDATE sequences SET state = 'kept', shard = ?1, row_json = ?2, "
                               "frames = ?3, stage = NULL, reason = NULL, message = NULL, "
                               "finished_at = ") +
                       kNow + " WHERE id = ?4 AND state = 'pending'",
                   path, "CommitKept(" + shard + ")");
  for (const KeptSequence& row : rows) {
    update.Bind(1, shard).BindOrNull(2, row.row_json).Bind(3, row.frames).Bind(4, row.id).Run();
    if (sqlite3_changes(db_) != 1) {
      throw Error("ledger " + path + ": CommitKept(" + shard +
                  ") refused, nothing committed: " + DescribeNotPending(db_, path, row.id));
    }
    update.Reset();
  }
  txn.Commit();
}

void Ledger::CommitRejected(const RejectedSequence& row) {
  UseGuard guard(*this);
  const std::string path = path_.string();
  if (row.state != SequenceState::kDropped && row.state != SequenceState::kFailed) {
    throw Error("ledger " + path + ": CommitRejected('" + row.id + "') with state " +
                std::string(ToString(row.state)) + " (must be dropped or failed)");
  }
  if (row.reason.empty()) {
    throw Error("ledger " + path + ": CommitRejected('" + row.id + "') without a reason");
  }
  Transaction txn(db_, path, "CommitRejected");
  Statement update(db_,
                   std::string("UPDATE sequences SET state = ?1, stage = ?2, reason = ?3, "
                               "message = ?4, row_json = ?5, frames = ?6, shard = NULL, "
                               "finished_at = ") +
                       kNow + " WHERE id = ?7 AND state = 'pending'",
                   path, "CommitRejected('" + row.id + "')");
  update.Bind(1, ToString(row.state))
      .BindOrNull(2, row.stage)
      .Bind(3, row.reason)
      .BindOrNull(4, row.message)
      .BindOrNull(5, row.row_json)
      .Bind(6, row.frames)
      .Bind(7, row.id)
      .Run();
  if (sqlite3_changes(db_) != 1) {
    throw Error("ledger " + path +
                ": CommitRejected refused: " + DescribeNotPending(db_, path, row.id));
  }
  txn.Commit();
}

int64_t Ledger::RequeueFailed() {
  UseGuard guard(*this);
  const std::string path = path_.string();
  Transaction txn(db_, path, "RequeueFailed");
  Statement update(db_,
                   "UPDATE sequences SET state = 'pending', stage = NULL, reason = NULL, "
                   "message = NULL, row_json = NULL, frames = NULL, finished_at = NULL "
                   "WHERE state = 'failed'",
                   path, "RequeueFailed");
  update.Run();
  const int64_t changed = sqlite3_changes(db_);
  txn.Commit();
  return changed;
}

std::optional<SequenceState> Ledger::StateOf(const std::string& id) const {
  UseGuard guard(*this);
  Statement s(db_, "SELECT state FROM sequences WHERE id = ?1", path_.string(), "StateOf");
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return ParseSequenceState(s.Text(0));
}

std::optional<LedgerRow> Ledger::Find(const std::string& id) const {
  UseGuard guard(*this);
  Statement s(db_, std::string("SELECT ") + kRowColumns + " FROM sequences WHERE id = ?1",
              path_.string(), "Find");
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadRow(s);
}

std::vector<std::string> Ledger::Pending() const {
  UseGuard guard(*this);
  Statement s(db_, "SELECT id FROM sequences WHERE state = 'pending' ORDER BY id", path_.string(),
              "Pending");
  std::vector<std::string> ids;
  while (s.Step()) ids.push_back(s.Text(0));
  return ids;
}

std::map<SequenceState, int64_t> Ledger::CountsByState() const {
  UseGuard guard(*this);
  std::map<SequenceState, int64_t> counts = {{SequenceState::kPending, 0},
                                             {SequenceState::kKept, 0},
                                             {SequenceState::kDropped, 0},
                                             {SequenceState::kFailed, 0}};
  Statement s(db_, "SELECT state, count(*) FROM sequences GROUP BY state", path_.string(),
              "CountsByState");
  while (s.Step()) counts[ParseSequenceState(s.Text(0))] = s.Int(1);
  return counts;
}

std::vector<ReasonCount> Ledger::CountsByReason() const {
  UseGuard guard(*this);
  Statement s(db_,
              "SELECT state, coalesce(stage, ''), reason, count(*) FROM sequences "
              "WHERE state IN ('dropped', 'failed') GROUP BY 1, 2, 3 ORDER BY 1, 2, 3",
              path_.string(), "CountsByReason");
  std::vector<ReasonCount> counts;
  while (s.Step()) {
    counts.push_back({ParseSequenceState(s.Text(0)), s.Text(1), s.Text(2), s.Int(3)});
  }
  return counts;
}

std::set<std::string> Ledger::KeptShards() const {
  UseGuard guard(*this);
  Statement s(db_, "SELECT DISTINCT shard FROM sequences WHERE state = 'kept' AND shard != ''",
              path_.string(), "KeptShards");
  std::set<std::string> shards;
  while (s.Step()) shards.insert(s.Text(0));
  return shards;
}

void Ledger::ForEachRow(const std::function<void(const LedgerRow&)>& fn,
                        std::optional<SequenceState> state) const {
  UseGuard guard(*this);
  std::string sql = std::string("SELECT ") + kRowColumns + " FROM sequences";
  if (state.has_value()) sql += " WHERE state = ?1";
  sql += " ORDER BY id";
  Statement s(db_, sql, path_.string(), "ForEachRow");
  if (state.has_value()) s.Bind(1, ToString(*state));
  while (s.Step()) fn(ReadRow(s));
}

std::optional<std::string> Ledger::GetMeta(const std::string& key) const {
  UseGuard guard(*this);
  Statement s(db_, "SELECT value FROM meta WHERE key = ?1", path_.string(),
              "GetMeta('" + key + "')");
  s.Bind(1, key);
  if (!s.Step()) return std::nullopt;
  return s.Text(0);
}

void Ledger::SetMeta(const std::string& key, const std::string& value) {
  UseGuard guard(*this);
  Statement s(db_,
              "INSERT INTO meta (key, value) VALUES (?1, ?2) "
              "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
              path_.string(), "SetMeta('" + key + "')");
  s.Bind(1, key).Bind(2, value).Run();
}

}  // namespace ikeer::curation
