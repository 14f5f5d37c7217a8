// The in-order commit side of one task of a run: what happens to a finished sequence once every
// sequence before it (in the task's corpus order) is committed. Its report and side files are
// written atomically; a kept sequence's samples go into its split's shard writer and its ledger
// row waits until that shard is renamed into place (so a crash never leaves the ledger pointing
// at a shard that does not exist); a dropped or failed one is committed to the ledger at once
// and logged. The runner (runner.h) calls it under its lock, one sequence at a time.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "curation/job_config.h"
#include "curation/ledger.h"
#include "curation/progress.h"
#include "curation/run_layout.h"
#include "curation/run_log.h"
#include "curation/sample_encoder.h"
#include "curation/shard_writer.h"
#include "io/sequence_ref.h"

namespace ikeer::curation {

// One processed and encoded sequence, ready to commit.
struct FinishedSequence {
  io::SequenceRef ref;
  EncodedSequence encoded;
  nlohmann::json trace;  // the stage runs (SequenceProcessor::Run)
  int64_t frames = 0;    // source frames
};

class TaskCommitter {
 public:
  // `ledger`, `log` and `progress` must outlive the committer.
  TaskCommitter(const RunLayout& layout, int task, const JobConfig& job, Ledger* ledger,
                RunLog* log, Progress* progress);

  // Commits `f` (its payload is moved out).
  void Commit(FinishedSequence& f);
  // Closes every open shard and commits the rows waiting for it (not after a simulated kill:
  // the open shards then stay temporaries, as a real kill leaves them).
  void FinishShards();

  int64_t done() const { return done_; }
  int64_t frames() const { return frames_; }

 private:
  // A shard was renamed into place: commit the kept rows whose samples it holds.
  void CommitShard(const FinishedShard& shard);

  const RunLayout& layout_;
  const int task_;
  const JobConfig& job_;
  Ledger* ledger_;
  RunLog* log_;
  Progress* progress_;
  ShardLimits limits_;
  std::map<std::string, std::unique_ptr<ShardWriter>> writers_;  // per split
  // Kept sequences whose samples sit in a shard that is not finished yet: last key -> row.
  std::map<std::string, KeptSequence> waiting_;
  int64_t done_ = 0, frames_ = 0, kept_ = 0, dropped_ = 0, failed_ = 0;
};

}  // namespace ikeer::curation
