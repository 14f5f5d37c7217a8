#include "curation/runner.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

#include "curation/core/diagnostics.h"
#include "curation/core/frame_ranges.h"
#include "curation/fault_injection.h"
#include "curation/job_config.h"
#include "curation/ledger.h"
#include "curation/progress.h"
#include "curation/run_layout.h"
#include "curation/run_outputs.h"
#include "curation/sample_encoder.h"
#include "curation/shard_writer.h"
#include "io/atomic_file.h"
#include "io/hash.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// The run log: timestamped lines in OUT/logs/task-NNN.log (appended across resumes).
class RunLog {
 public:
  explicit RunLog(const fs::path& path) {
    fs::create_directories(path.parent_path());
    out_.open(path, std::ios::app);
  }
  void Line(const std::string& text) {
    std::lock_guard<std::mutex> lock(mu_);
    out_ << UtcNow() << " " << text << "\n";
    out_.flush();
  }

 private:
  std::mutex mu_;
  std::ofstream out_;
};

// Flattens nested JSON into "a.b[2].c" -> value, to say what changed between two configs.
void Flatten(const json& j, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
  } else if (j.is_array() && !j.empty() && (j[0].is_object() || j[0].is_array())) {
    for (size_t i = 0; i < j.size(); ++i) {
      Flatten(j[i], prefix + "[" + std::to_string(i) + "]", out);
    }
  } else {
    (*out)[prefix] = j.dump();
  }
}

std::string DescribeChanges(const json& before, const json& after) {
  std::map<std::string, std::string> a, b;
  Flatten(before, "", &a);
  Flatten(after, "", &b);
  std::string out;
  int n = 0;
  for (const auto& [k, v] : b) {
    auto it = a.find(k);
    if (it == a.end()) {
      out += "\n  " + k + ": (absent) -> " + v;
      ++n;
    } else if (it->second != v) {
      out += "\n  " + k + ": " + it->second + " -> " + v;
      ++n;
    }
    if (n >= 20) break;
  }
  for (const auto& [k, v] : a) {
    if (n >= 20) break;
    if (!b.count(k)) {
      out += "\n  " + k + ": " + v + " -> (absent)";
      ++n;
    }
  }
  return out;
}

// run.json: written once by the first task to start (atomically, never overwritten unless
// --restart), checked by every later start.
void CheckOrWriteRunJson(const RunLayout& layout, const json& info, bool restart) {
  const fs::path path = layout.run_json();
  if (fs::exists(path) && !restart) {
    json old;
    try {
      std::ifstream in(path);
      old = json::parse(in);
    } catch (const std::exception& e) {
      throw Error(path.string() + ": unreadable (" + e.what() +
                  "); use --restart to start this output folder over");
    }
    std::string why;
    for (const char* key : {"ikeer_version", "config_hash", "robot_hash", "num_tasks"}) {
      if (old.value(key, json()) != info.value(key, json())) {
        why += std::string("\n ") + key + ": " + old.value(key, json()).dump() + " -> " +
               info.value(key, json()).dump();
      }
    }
    if (!why.empty()) {
      const std::string changes = DescribeChanges(old.value("config", json::object()),
                                                  info.value("config", json::object()));
      throw ConfigError({{path.string(), 0, "",
                          "this output folder holds a run with different settings; refusing to "
                          "resume into it (use --restart to start over, or another --out):" +
                              why + (changes.empty() ? "" : "\n changed settings:" + changes)}});
    }
    return;
  }
  io::WriteFileAtomically(path, info.dump(2) + "\n");
}

void ClearTask(const RunLayout& layout, int task) {
  std::error_code ec;
  fs::remove(layout.ledger(task), ec);
  fs::remove(layout.ledger(task).string() + "-wal", ec);
  fs::remove(layout.ledger(task).string() + "-shm", ec);
  fs::remove_all(layout.task_dir(task), ec);
  if (fs::exists(layout.shards_dir())) {
    char tag[16];
    std::snprintf(tag, sizeof(tag), "-%03d-", task);
    for (const auto& e : fs::directory_iterator(layout.shards_dir())) {
      const std::string name = e.path().filename().string();
      if (name.find(tag) != std::string::npos) fs::remove(e.path(), ec);
    }
  }
}

// One finished sequence waiting in the reorder window.
struct Finished {
  io::SequenceRef ref;
  EncodedSequence encoded;
  json trace;
  int64_t frames = 0;
};

// One stage run in the ledger's trace (what stats.json counts): `decision` is keep/drop/fail,
// or "trim" for a drop the trim policy turned into a cut.
json TraceEntry(const StageOutcome& o, const char* decision) {
  json t = {{"stage", o.stage}, {"decision", decision}, {"seconds", o.seconds}};
  if (!o.reason.empty()) t["reason"] = o.reason;
  return t;
}

// Runs one sequence through one worker's stage instances, applying the job's trim policy: a
// Drop that names bad frames cuts the (piece of the) record at them (margin, shortest piece),
// and the same stage, then the rest, runs on each clean piece as a record of its own
// (SliceSequence). Pieces are processed depth-first in time order, so the result and the trace
// do not depend on the thread.
class SequenceProcessor {
 public:
  SequenceProcessor(const JobConfig& job, const std::vector<std::unique_ptr<Stage>>& stages)
      : job_(job), stages_(stages) {}

  ProcessedSequence Run(Sequence seq, json* trace) {
    ProcessedSequence out;
    *trace = json::array();
    RunFrom(std::move(seq), 0, 0, &out, trace);
    return out;
  }

 private:
  StageOutcome RunStage(size_t k, Sequence& seq, std::vector<FrameRange>* bad) {
    StageOutcome o;
    o.stage = job_.stages[k].id;
    const auto t0 = std::chrono::steady_clock::now();
    StageResult r;
    try {
      r = stages_[k]->Process(seq);
    } catch (const Error& e) {
      r = StageResult::Fail("error", e.what());
    } catch (const std::exception& e) {
      r = StageResult::Fail("internal_error", std::string("unexpected: ") + e.what());
    }
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    o.decision = r.decision;
    o.reason = std::move(r.reason);
    o.details = std::move(r.details);
    o.metrics = std::move(r.metrics);
    *bad = std::move(r.bad_frames);
    return o;
  }

  // Stages k... on `seq`; its final record (or, when cut, its pieces') goes to out->pieces.
  void RunFrom(Sequence seq, size_t k, int depth, ProcessedSequence* out, json* trace) {
    for (; k < stages_.size(); ++k) {
      std::vector<FrameRange> bad;
      StageOutcome o = RunStage(k, seq, &bad);
      if (o.decision == Decision::kDrop && job_.trim.enabled() && !bad.empty() &&
          Cut(seq, k, depth, &o, bad, out, trace)) {
        return;
      }
      trace->push_back(TraceEntry(o, DecisionName(o.decision)));
      const bool stop = o.decision != Decision::kKeep;
      seq.outcomes.push_back(std::move(o));
      if (stop) break;
    }
    if (depth == 0) out->source_frames = seq.frames();
    out->pieces.push_back(std::move(seq));
  }

  // Cuts `seq` at the frames stage k blamed and runs the clean pieces on from stage k. Returns
  // false when nothing is kept (the drop stands; the attempt is recorded) or, turning *o into a
  // failure, when the record cannot be sliced.
  bool Cut(Sequence& seq, size_t k, int depth, StageOutcome* o, std::vector<FrameRange> bad,
           ProcessedSequence* out, json* trace) {
    const int T = seq.frames();
    std::sort(bad.begin(), bad.end(),
              [](const FrameRange& a, const FrameRange& b) { return a.begin < b.begin; });
    std::vector<FrameRange> blamed;  // clipped to the record, merged
    for (const FrameRange& r : bad) {
      const FrameRange c{std::max(0, r.begin), std::min(T, r.end)};
      if (c.end <= c.begin) continue;
      if (!blamed.empty() && c.begin <= blamed.back().end) {
        blamed.back().end = std::max(blamed.back().end, c.end);
      } else {
        blamed.push_back(c);
      }
    }
    if (blamed.empty()) return false;  // no frame of this record: a plain drop

    const int offset = seq.frame_offset;
    auto source = [offset](std::vector<FrameRange> ranges) {
      for (FrameRange& r : ranges) r = {r.begin + offset, r.end + offset};
      return ranges;
    };
    TrimCut cut;
    cut.stage = o->stage;
    cut.reason = o->reason;
    cut.details = o->details;
    cut.metrics = o->metrics;
    cut.seconds = o->seconds;
    cut.depth = depth;
    cut.span = {offset, offset + T};
    cut.bad = source(blamed);
    if (depth >= job_.trim.max_depth) {
      cut.note = "trim.max_depth " + std::to_string(job_.trim.max_depth) +
                 " reached: the piece is dropped";
      out->cuts.push_back(std::move(cut));
      return false;
    }
    const double fps = seq.fps();
    const int min_frames = job_.trim.MinPieceFrames(fps);
    const std::vector<FrameRange> pieces =
        CleanPieces(Dilate(blamed, job_.trim.MarginFrames(fps), T), T, min_frames);
    if (pieces.empty()) {
      cut.note = "no clean piece of at least " + std::to_string(min_frames) +
                 " frames (trim.min_piece_s) is left: dropped";
      out->cuts.push_back(std::move(cut));
      return false;
    }
    std::vector<Sequence> children;
    try {
      for (const FrameRange& p : pieces) children.push_back(SliceSequence(seq, p));
    } catch (const Error& e) {
      *o = {o->stage, Decision::kFail, "trim_error", e.what(), o->metrics, o->seconds};
      return false;
    }
    cut.pieces = source(pieces);
    out->cuts.push_back(std::move(cut));
    if (depth == 0) {
      out->source_frames = T;
      out->shared_outcomes = seq.outcomes.size();
    }
    trace->push_back(TraceEntry(*o, "trim"));
    seq = Sequence();  // the pieces hold what is still needed
    for (Sequence& child : children) RunFrom(std::move(child), k, depth + 1, out, trace);
    return true;
  }

  const JobConfig& job_;
  const std::vector<std::unique_ptr<Stage>>& stages_;
};

}  // namespace

RunSummary RunJob(const RunOptions& options, JobRegistries registries) {
  const auto t_start = std::chrono::steady_clock::now();
  const OpenedJob opened =
      OpenJob(std::move(registries), {options.config_file, options.overrides, options.out_dir});
  const JobConfig& job = opened.config;
  const StageRegistry* registry = &opened.stages;
  const JobResources& resources = opened.resources;

  // ---- where and which part ------------------------------------------------------------
  const std::string& out = opened.out_dir;
  if (out.empty()) {
    throw ConfigError({{job.file, 0, "output.dir", "no output folder: set output.dir or --out"}});
  }
  if (options.num_tasks < 1 || options.task < 0 || options.task >= options.num_tasks) {
    throw ConfigError(
        {{"", 0, "--shard",
          "task " + std::to_string(options.task) + " of " + std::to_string(options.num_tasks) +
              " is not a valid I/N (0 <= I < N)"}});
  }
  const RunLayout layout{out};
  const int task = options.task;

  // ---- this task's part of the corpus ----------------------------------------------------
  std::vector<io::SequenceRef> refs;
  for (io::SequenceRef& r : opened.SelectSequences()) {
    if (io::ShardOf(r.id, options.num_tasks) == task) refs.push_back(std::move(r));
  }

  // ---- run.json, ledger, leftovers of a killed run ---------------------------------------
  try {
    PrepareOutputDir(layout.root);
  } catch (const Error& e) {
    throw ConfigError({{job.file, 0, options.out_dir.empty() ? "output.dir" : "--out", e.what()}});
  }
  const std::string config_hash = job.Hash();
  json run_info = {{"ikeer_version", IKEER_VERSION},
                   {"config_hash", config_hash},
                   {"robot_hash", resources.robot_hash},
                   {"num_tasks", options.num_tasks},
                   {"job_file", job.file},
                   {"job_name", job.name},
                   {"config", job.SemanticJson()}};
  if (options.restart) ClearTask(layout, task);
  CheckOrWriteRunJson(layout, run_info, options.restart);

  fs::create_directories(layout.ledger_dir());
  LedgerOptions ledger_options;
  ledger_options.expect_existing = layout.HasCommittedOutputs(task);
  Ledger ledger(layout.ledger(task), ledger_options);
  if (auto h = ledger.GetMeta("config_hash"); h && *h != config_hash) {
    throw ConfigError({{layout.ledger(task).string(), 0, "",
                        "ledger belongs to another config (hash " + *h + "); use --restart"}});
  }
  ledger.SetMeta("config_hash", config_hash);
  ledger.SetMeta("task", std::to_string(task));
  ledger.SetMeta("num_tasks", std::to_string(options.num_tasks));
  {
    std::vector<PendingSequence> pending;
    for (const auto& r : refs) pending.push_back({r.id, r.split});
    ledger.RegisterPending(pending);
  }
  if (options.retry_failed) ledger.RequeueFailed();
  std::set<std::string> splits;
  for (const auto& r : refs) splits.insert(r.split);
  const std::set<std::string> committed_shards = ledger.KeptShards();
  fs::create_directories(layout.shards_dir());
  for (const std::string& split : splits) {
    ShardWriter::RemoveStaleTemporaries(layout.shards_dir(), split, task);
    ShardWriter::RemoveOrphanShards(layout.shards_dir(), split, task, committed_shards);
  }

  std::vector<io::SequenceRef> todo;
  {
    const std::vector<std::string> pending_ids = ledger.Pending();
    const std::set<std::string> pending(pending_ids.begin(), pending_ids.end());
    for (const auto& r : refs) {
      if (pending.count(r.id)) todo.push_back(r);
    }
  }
  RemoveStaleExportTemporaries(layout.root, ledger.Pending());

  RunSummary summary;
  summary.out_dir = out;
  summary.task = task;
  summary.num_tasks = options.num_tasks;
  summary.selected = static_cast<int64_t>(refs.size());
  summary.already_done = summary.selected - static_cast<int64_t>(todo.size());

  RunLog log(layout.log(task));
  log.Line("start job=" + job.name + " config=" + job.file + " config_hash=" + config_hash +
           " task=" + std::to_string(task) + "/" + std::to_string(options.num_tasks) +
           " selected=" + std::to_string(refs.size()) + " todo=" + std::to_string(todo.size()));

  // ---- process in parallel, commit in order ----------------------------------------------
  EncodeContext ectx;
  ectx.config_hash = config_hash;
  ectx.robot_hash = resources.robot_hash;
  if (resources.robot) {
    ectx.robot_name = resources.robot->name;
    ectx.joint_names = resources.robot->joint_names;
  }
  ectx.corpus_root = opened.corpus->root();
  ectx.write_audio = job.output.write_audio;
  ectx.robot = resources.robot.get();
  ectx.exports = MakeExportSettings(job.output.exports, job.output.gmr_export,
                                    job.output.tracking_fps, ectx.robot);

  int threads = options.threads >= 0 ? options.threads : static_cast<int>(job.run.threads);
  if (threads <= 0) threads = omp_get_num_procs();
  threads = std::max(1, std::min<int>(threads, std::max<size_t>(1, todo.size())));
  Eigen::setNbThreads(1);  // parallelism is across sequences; each worker is single-threaded

  ShardLimits limits;
  limits.max_bytes = static_cast<uint64_t>(job.output.shard_max_bytes);
  limits.max_samples = job.output.shard_max_samples;
  std::map<std::string, std::unique_ptr<ShardWriter>> writers;
  // Kept sequences whose samples sit in a shard that is not finished yet: key -> waiting row.
  std::map<std::string, KeptSequence> waiting;
  std::map<std::string, std::string> waiting_id_of_key;

  Progress progress(
      Progress::ParseMode(options.progress.empty() ? job.run.progress : options.progress),
      summary.selected, summary.already_done);
  int64_t done = 0, frames_done = 0, kept = 0, dropped = 0, failed = 0;

  auto commit_finished_shard = [&](const FinishedShard& shard) {
    FaultPoint("shard_renamed");
    std::vector<KeptSequence> rows;
    for (const std::string& key : shard.keys) {
      auto it = waiting.find(key);
      if (it == waiting.end()) continue;
      json payload = json::parse(it->second.row_json);
      SetSampleShards(&payload["row"], shard.name);  // a sequence's samples share one shard
      it->second.row_json = payload.dump();
      rows.push_back(std::move(it->second));
      waiting.erase(it);
    }
    ledger.CommitKept(shard.name, rows);
    FaultPoint("kept_committed");
  };

  auto commit = [&](Finished& f) {
    if (!f.encoded.trim_note.empty()) log.Line(f.encoded.trim_note);
    const std::string report_path = layout.report(f.ref.id).string();
    if (job.output.reports) io::WriteFileAtomically(report_path, f.encoded.report.dump(1) + "\n");
    for (const auto& [name, bytes] : f.encoded.side_files) {
      io::WriteFileAtomically(layout.root / name, bytes);
    }
    const Decision d = f.encoded.decision;
    if (d == Decision::kKeep) {
      ++kept;
      KeptSequence row{f.ref.id, LedgerPayload(f.encoded.row, f.trace).dump(), f.frames};
      if (f.encoded.samples.empty()) {
        ledger.CommitKept("", {row});
      } else {
        auto& writer = writers[f.ref.split];
        if (!writer) {
          writer = std::make_unique<ShardWriter>(
              layout.shards_dir(), f.ref.split, task,
              ShardWriter::NextShardIndex(layout.shards_dir(), f.ref.split, task), limits);
        }
        const std::string last_key = f.encoded.samples.back().key;
        waiting.emplace(last_key, std::move(row));
        // All pieces of a sequence go into one shard, so its ledger commit is one step.
        for (const FinishedShard& s : writer->AddGroup(f.encoded.samples)) {
          commit_finished_shard(s);
        }
        FaultPoint("sample_added");
      }
    } else {
      d == Decision::kDrop ? ++dropped : ++failed;
      RejectedSequence row;
      row.id = f.ref.id;
      row.state = d == Decision::kDrop ? SequenceState::kDropped : SequenceState::kFailed;
      row.stage = f.encoded.row.value("stage", "");
      row.reason = f.encoded.row.value("reason", "");
      if (row.reason.empty()) row.reason = "unspecified";
      row.message = f.encoded.row.value("details", "");
      row.row_json = LedgerPayload(f.encoded.row, f.trace).dump();
      row.frames = f.frames;
      ledger.CommitRejected(row);
      FaultPoint("rejected_committed");
      log.Line(std::string(d == Decision::kDrop ? "drop " : "FAIL ") + f.ref.id +
               " stage=" + row.stage + " reason=" + row.reason + " " + row.message);
    }
    ++done;
    frames_done += f.frames;
    progress.Update(done, frames_done, kept, dropped, failed);
  };

  std::mutex mu;
  std::condition_variable cv;
  size_t next_fetch = 0, next_commit = 0;
  std::map<size_t, Finished> ready;
  const size_t window = 2 * static_cast<size_t>(threads) + 2;
  std::exception_ptr error;
  bool stop = false;
  const size_t n = todo.size();
  const int64_t stop_after = options.stop_after;

#pragma omp parallel num_threads(threads)
  {
    std::vector<std::unique_ptr<Stage>> stages;
    try {
      for (const StageConfig& sc : job.stages) {
        stages.push_back(registry->Find(sc.stage)->create(sc.params, resources));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      stop = true;
      cv.notify_all();
    }
    SequenceProcessor processor(job, stages);
    while (true) {
      size_t i;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return stop || next_fetch >= n || next_fetch < next_commit + window; });
        if (stop || next_fetch >= n) break;
        i = next_fetch++;
      }
      Finished f;
      f.ref = todo[i];
      {
        Sequence seq;
        seq.ref = todo[i];
        ProcessedSequence processed = processor.Run(std::move(seq), &f.trace);
        f.frames = processed.source_frames;
        try {
          f.encoded = EncodeProcessed(processed, ectx);
        } catch (const std::exception& e) {
          // Encoding a broken record must not take the job down: record it as a failure.
          Sequence& s = processed.pieces.front();
          if (processed.trimmed()) s.outcomes.resize(processed.shared_outcomes);
          s.outcomes.push_back({"encode", Decision::kFail, "encode_error", e.what(), {}, 0});
          f.encoded = EncodeSequence(s, ectx);
        }
      }
      {
        std::lock_guard<std::mutex> lock(mu);
        ready.emplace(i, std::move(f));
        try {
          while (!stop && !ready.empty() && ready.begin()->first == next_commit) {
            auto node = ready.extract(ready.begin());
            commit(node.mapped());
            ++next_commit;
            if (stop_after > 0 && static_cast<int64_t>(next_commit) >= stop_after) stop = true;
          }
        } catch (...) {
          if (!error) error = std::current_exception();
          stop = true;
        }
        cv.notify_all();
      }
    }
  }
  if (error) std::rethrow_exception(error);

  const bool simulated_kill =
      stop_after > 0 && static_cast<int64_t>(next_commit) >= stop_after && next_commit < n;
  if (!simulated_kill) {
    for (auto& [split, writer] : writers) {
      if (auto s = writer->FinishShard()) commit_finished_shard(*s);
    }
  }
  progress.Finish();

  // ---- listings --------------------------------------------------------------------------
  WriteTaskOutputs(layout, ledger, task);
  TaskStatus st = ReadTaskStatus(layout, task);
  summary.kept = st.kept;
  summary.dropped = st.dropped;
  summary.failed = st.failed;
  summary.pending = st.pending;
  summary.processed = done;
  summary.frames = frames_done;
  if (options.num_tasks == 1 && st.pending == 0) {
    MergeRun(layout, 1);
    summary.merged = true;
  }
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  log.Line("end processed=" + std::to_string(done) + " kept=" + std::to_string(st.kept) +
           " dropped=" + std::to_string(st.dropped) + " failed=" + std::to_string(st.failed) +
           " pending=" + std::to_string(st.pending));
  return summary;
}

}  // namespace ikeer::curation
