#include "curation/runner.h"

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <set>

#include "curation/core/diagnostics.h"
#include "curation/job_config.h"
#include "curation/ledger.h"
#include "curation/ordered_parallel.h"
#include "curation/progress.h"
#include "curation/run_info.h"
#include "curation/run_layout.h"
#include "curation/run_log.h"
#include "curation/run_outputs.h"
#include "curation/sample_encoder.h"
#include "curation/sequence_processor.h"
#include "curation/shard_writer.h"
#include "curation/task_committer.h"
#include "io/hash.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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

// The task's ledger (created, or reopened on a resume), which must belong to `config_hash`.
std::unique_ptr<Ledger> OpenTaskLedger(const RunLayout& layout, int task, int num_tasks,
                                       const std::string& config_hash) {
  fs::create_directories(layout.ledger_dir());
  LedgerOptions ledger_options;
  ledger_options.expect_existing = layout.HasCommittedOutputs(task);
  auto ledger = std::make_unique<Ledger>(layout.ledger(task), ledger_options);
  if (auto h = ledger->GetMeta("config_hash"); h && *h != config_hash) {
    throw ConfigError({{layout.ledger(task).string(), 0, "",
                        "ledger belongs to another config (hash " + *h + "); use --restart"}});
  }
  ledger->SetMeta("config_hash", config_hash);
  ledger->SetMeta("task", std::to_string(task));
  ledger->SetMeta("num_tasks", std::to_string(num_tasks));
  return ledger;
}

// Registers the task's sequences (`refs`) in the ledger, requeues the failed ones when asked,
// removes what a killed run left (temporary and orphan shards, export temporaries) and returns
// the sequences still to process, in corpus order.
std::vector<io::SequenceRef> RegisterAndClean(const RunLayout& layout, int task,
                                              const std::vector<io::SequenceRef>& refs,
                                              bool retry_failed, Ledger* ledger) {
  {
    std::vector<PendingSequence> pending;
    for (const auto& r : refs) pending.push_back({r.id, r.split});
    ledger->RegisterPending(pending);
  }
  if (retry_failed) ledger->RequeueFailed();
  std::set<std::string> splits;
  for (const auto& r : refs) splits.insert(r.split);
  const std::set<std::string> committed_shards = ledger->KeptShards();
  fs::create_directories(layout.shards_dir());
  for (const std::string& split : splits) {
    ShardWriter::RemoveStaleTemporaries(layout.shards_dir(), split, task);
    ShardWriter::RemoveOrphanShards(layout.shards_dir(), split, task, committed_shards);
  }
  std::vector<io::SequenceRef> todo;
  const std::vector<std::string> pending_ids = ledger->Pending();
  const std::set<std::string> pending(pending_ids.begin(), pending_ids.end());
  for (const auto& r : refs) {
    if (pending.count(r.id)) todo.push_back(r);
  }
  RemoveStaleExportTemporaries(layout.root, pending_ids);
  return todo;
}

// What the encoder needs of the job: identities (hashes, robot, joints), the corpus root for
// relative paths, and the output options.
EncodeContext MakeEncodeContext(const OpenedJob& opened, const std::string& config_hash) {
  const JobConfig& job = opened.config;
  const JobResources& resources = opened.resources;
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

  return ectx;
}

// One sequence through the stages and the encoder. Encoding a broken record must not take the
// job down: it is recorded as a failure of that sequence.
FinishedSequence ProcessAndEncode(const io::SequenceRef& ref, SequenceProcessor& processor,
                                  const EncodeContext& ectx) {
  FinishedSequence f;
  f.ref = ref;
  Sequence seq;
  seq.ref = ref;
  ProcessedSequence processed = processor.Run(std::move(seq), &f.trace);
  f.frames = processed.source_frames;
  try {
    f.encoded = EncodeProcessed(processed, ectx);
  } catch (const std::exception& e) {
    Sequence& s = processed.pieces.front();
    if (processed.trimmed()) s.outcomes.resize(processed.shared_outcomes);
    s.outcomes.push_back({"encode", Decision::kFail, "encode_error", e.what(), {}, 0});
    f.encoded = EncodeSequence(s, ectx);
  }
  return f;
}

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
  const RunInfo run_info = MakeRunInfo(job, resources.robot_hash, options.num_tasks);
  if (options.restart) ClearTask(layout, task);
  CheckOrWriteRunInfo(layout, run_info, options.restart);

  const std::unique_ptr<Ledger> ledger =
      OpenTaskLedger(layout, task, options.num_tasks, config_hash);
  const std::vector<io::SequenceRef> todo =
      RegisterAndClean(layout, task, refs, options.retry_failed, ledger.get());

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
  const EncodeContext ectx = MakeEncodeContext(opened, config_hash);

  int threads = options.threads >= 0 ? options.threads : static_cast<int>(job.run.threads);
  if (threads <= 0) threads = omp_get_num_procs();
  threads = std::max(1, std::min<int>(threads, std::max<size_t>(1, todo.size())));
  Eigen::setNbThreads(1);  // parallelism is across sequences; each worker is single-threaded

  Progress progress(
      Progress::ParseMode(options.progress.empty() ? job.run.progress : options.progress),
      summary.selected, summary.already_done);
  TaskCommitter committer(layout, task, job, ledger.get(), &log, &progress);
  const int64_t stop_after = options.stop_after;
  // Each worker: its own stage instances (stages are per thread by contract) and processor.
  const auto make_worker = [&] {
    auto stages = std::make_shared<std::vector<std::unique_ptr<Stage>>>();
    for (const StageConfig& sc : job.stages) {
      stages->push_back(registry->Find(sc.stage)->create(sc.params, resources));
    }
    return [&, stages, processor = SequenceProcessor(job, *stages)](size_t i) mutable {
      return ProcessAndEncode(todo[i], processor, ectx);
    };
  };
  const size_t committed = OrderedParallel<FinishedSequence>(
      todo.size(), threads, 2 * static_cast<size_t>(threads) + 2, make_worker,
      [&](FinishedSequence& f) {
        committer.Commit(f);
        return !(stop_after > 0 && static_cast<int64_t>(committer.done()) >= stop_after);
      });
  const bool simulated_kill =
      stop_after > 0 && static_cast<int64_t>(committed) >= stop_after && committed < todo.size();
  if (!simulated_kill) committer.FinishShards();
  progress.Finish();

  // ---- listings --------------------------------------------------------------------------
  WriteTaskOutputs(layout, *ledger, task);
  TaskStatus st = ReadTaskStatus(layout, task);
  summary.kept = st.kept;
  summary.dropped = st.dropped;
  summary.failed = st.failed;
  summary.pending = st.pending;
  summary.processed = committer.done();
  summary.frames = committer.frames();
  if (options.num_tasks == 1 && st.pending == 0) {
    MergeRun(layout, 1);
    summary.merged = true;
  }
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  log.Line("end processed=" + std::to_string(committer.done()) +
           " kept=" + std::to_string(st.kept) + " dropped=" + std::to_string(st.dropped) +
           " failed=" + std::to_string(st.failed) + " pending=" + std::to_string(st.pending));
  return summary;
}

}  // namespace ikeer::curation
