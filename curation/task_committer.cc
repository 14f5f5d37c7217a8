#include "curation/task_committer.h"

#include <utility>
#include <vector>

#include "curation/fault_injection.h"
#include "curation/run_outputs.h"
#include "io/atomic_file.h"

namespace ikeer::curation {

using nlohmann::json;

TaskCommitter::TaskCommitter(const RunLayout& layout, int task, const JobConfig& job,
                             Ledger* ledger, RunLog* log, Progress* progress)
    : layout_(layout), task_(task), job_(job), ledger_(ledger), log_(log), progress_(progress) {
  limits_.max_bytes = static_cast<uint64_t>(job.output.shard_max_bytes);
  limits_.max_samples = job.output.shard_max_samples;
}

void TaskCommitter::CommitShard(const FinishedShard& shard) {
  FaultPoint("shard_renamed");
  std::vector<KeptSequence> rows;
  for (const std::string& key : shard.keys) {
    auto it = waiting_.find(key);
    if (it == waiting_.end()) continue;
    json payload = json::parse(it->second.row_json);
    SetSampleShards(&payload["row"], shard.name);  // a sequence's samples share one shard
    it->second.row_json = payload.dump();
    rows.push_back(std::move(it->second));
    waiting_.erase(it);
  }
  ledger_->CommitKept(shard.name, rows);
  FaultPoint("kept_committed");
}

void TaskCommitter::Commit(FinishedSequence& f) {
  if (!f.encoded.trim_note.empty()) log_->Line(f.encoded.trim_note);
  const std::string report_path = layout_.report(f.ref.id).string();
  if (job_.output.reports) io::WriteFileAtomically(report_path, f.encoded.report.dump(1) + "\n");
  for (const auto& [name, bytes] : f.encoded.side_files) {
    io::WriteFileAtomically(layout_.root / name, bytes);
  }
  const Decision d = f.encoded.decision;
  if (d == Decision::kKeep) {
    ++kept_;
    KeptSequence row{f.ref.id, LedgerPayload(f.encoded.row, f.trace).dump(), f.frames};
    if (f.encoded.samples.empty()) {
      ledger_->CommitKept("", {row});
    } else {
      auto& writer = writers_[f.ref.split];
      if (!writer) {
        writer = std::make_unique<ShardWriter>(
            layout_.shards_dir(), f.ref.split, task_,
            ShardWriter::NextShardIndex(layout_.shards_dir(), f.ref.split, task_), limits_);
      }
      const std::string last_key = f.encoded.samples.back().key;
      waiting_.emplace(last_key, std::move(row));
      // All pieces of a sequence go into one shard, so its ledger commit is one step.
      for (const FinishedShard& s : writer->AddGroup(f.encoded.samples)) CommitShard(s);
      FaultPoint("sample_added");
    }
  } else {
    d == Decision::kDrop ? ++dropped_ : ++failed_;
    RejectedSequence row;
    row.id = f.ref.id;
    row.state = d == Decision::kDrop ? SequenceState::kDropped : SequenceState::kFailed;
    row.stage = f.encoded.row.value("stage", "");
    row.reason = f.encoded.row.value("reason", "");
    if (row.reason.empty()) row.reason = "unspecified";
    row.message = f.encoded.row.value("details", "");
    row.row_json = LedgerPayload(f.encoded.row, f.trace).dump();
    row.frames = f.frames;
    ledger_->CommitRejected(row);
    FaultPoint("rejected_committed");
    log_->Line(std::string(d == Decision::kDrop ? "drop " : "FAIL ") + f.ref.id +
               " stage=" + row.stage + " reason=" + row.reason + " " + row.message);
  }
  ++done_;
  frames_ += f.frames;
  progress_->Update(done_, frames_, kept_, dropped_, failed_);
}

void TaskCommitter::FinishShards() {
  for (auto& [split, writer] : writers_) {
    if (auto s = writer->FinishShard()) CommitShard(*s);
  }
}

}  // namespace ikeer::curation
