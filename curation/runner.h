// `ikeer run`: executes a job over its corpus — in parallel, streaming, resumable.
//
// Sequences are processed by OpenMP worker threads (each with its own stage instances, so one
// solver problem per worker) and committed strictly in corpus (id) order through a bounded
// reorder window: outputs are byte-identical whatever the thread count, and memory holds at
// most a few sequences per thread, however large the corpus.
//
// Crash safety: the task's SQLite ledger is the source of truth. A kept sequence is committed
// only after the shard holding it was fsynced and renamed into place; dropped and failed ones
// are committed as they come. Restarted into the same folder, the run skips what the ledger
// says is finished, deletes unfinished temporaries and uncommitted shards, and redoes the rest
// (byte-identical). A changed config, robot or program version is refused with what changed,
// unless `restart` is set.
//
// Trim policy (job `trim: {policy: trim}`, see job_config.h): when a stage drops a sequence and
// names the frames at fault, the engine cuts the record into its clean pieces (SliceSequence)
// and runs that stage again, then the rest, on each piece; a sequence's kept pieces are its
// samples, committed together in one shard like any sequence's. Stages only ever see a record.
#pragma once

#include <string>
#include <vector>

#include "curation/open_job.h"

namespace ikeer::curation {

struct RunOptions {
  std::string config_file;
  std::vector<std::string> overrides;  // --set key.path=value
  std::string out_dir;                 // --out (overrides output.dir)
  int threads = -1;                    // --threads (overrides run.threads); -1 = config
  int task = 0;                        // --shard I/N (or SLURM_ARRAY_TASK_ID/COUNT)
  int num_tasks = 1;
  bool restart = false;       // --restart: discard this task's previous outputs
  bool retry_failed = false;  // --retry-failed: process failed sequences again
  std::string progress;       // --progress (overrides run.progress); empty = config
  // For tests and tools: stop after this many committed sequences (0 = no limit), as if killed.
  int64_t stop_after = 0;
};

struct RunSummary {
  std::string out_dir;
  int task = 0;
  int num_tasks = 1;
  int64_t selected = 0;                                    // sequences of this task
  int64_t already_done = 0;                                // finished in an earlier run
  int64_t processed = 0;                                   // finished in this run
  int64_t kept = 0, dropped = 0, failed = 0, pending = 0;  // whole task, after this run
  int64_t frames = 0;                                      // frames processed in this run
  double seconds = 0;
  bool merged = false;  // global listings written (single-task runs)
};

// Runs the job. `registries` hold what the caller offers (the ikeer executable: the built-ins,
// curation/builtins/builtin_stages.h); the job is opened with them (OpenJob: plug-ins, config,
// robot, retarget section, corpus). Throws ConfigError for configuration problems (before any work
// is done), Error for others.
RunSummary RunJob(const RunOptions& options, JobRegistries registries);

}  // namespace ikeer::curation
