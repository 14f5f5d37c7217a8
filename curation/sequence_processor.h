// One sequence through one worker's stage instances, under the job's trim policy: a Drop that
// names bad frames cuts the (piece of the) record at them (trim.margin_s, trim.min_piece_s) and
// the same stage, then the rest, runs on each clean piece as a record of its own
// (SliceSequence). Pieces are processed depth-first in time order, so the result and the trace
// do not depend on the thread. The runner (runner.h) makes one per worker thread.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "curation/core/sequence.h"
#include "curation/core/stage.h"
#include "curation/job_config.h"
#include "curation/sample_encoder.h"

namespace ikeer::curation {

class SequenceProcessor {
 public:
  // `job` and `stages` (the job's stages, in its order) must outlive the processor.
  SequenceProcessor(const JobConfig& job, const std::vector<std::unique_ptr<Stage>>& stages)
      : job_(job), stages_(stages) {}

  // Runs `seq` through every stage; *trace receives one entry per stage run (the ledger's
  // trace: stage, decision — keep/drop/fail, or "trim" for a drop turned into a cut —, seconds,
  // reason). A stage that throws is a failure of that sequence, never of the job.
  ProcessedSequence Run(Sequence seq, nlohmann::json* trace);

 private:
  StageOutcome RunStage(size_t k, Sequence& seq, std::vector<FrameRange>* bad);
  void RunFrom(Sequence seq, size_t k, int depth, ProcessedSequence* out, nlohmann::json* trace);
  bool Cut(Sequence& seq, size_t k, int depth, StageOutcome* o, std::vector<FrameRange> bad,
           ProcessedSequence* out, nlohmann::json* trace);

  const JobConfig& job_;
  const std::vector<std::unique_ptr<Stage>>& stages_;
};

}  // namespace ikeer::curation
