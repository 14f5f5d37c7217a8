// The run's listings — manifest, rejected list, stats, shard indexes — regenerated from the
// ledgers, never appended to: after a crash and a resume they hold each sequence exactly once.
//
// Per task (OUT/tasks/task-NNN/): manifest.jsonl, rejected.jsonl, stats.json.
// Under the trim policy (run.json's config has `trim`), stats.json also has a `trim` section —
// sequences cut, pieces kept/dropped/failed, frames and seconds cut, per "stage/reason" — and
// each stage's entry a `trimmed` {reason: count}; after a cut every piece passes the stages as a
// unit of its own (the cutting stage again), so a stage's `in` counts sequences and pieces.
// rejected.jsonl lists a cut sequence only when none of its pieces was kept.
// Merged (OUT/): manifest.jsonl, rejected.jsonl, stats.json, {split}.index.json (wids shard
// index: {"__kind__": "wids-shard-index-v1", "wids_version": 1, "shardlist": [{"url",
// "nsamples"}]}). Rows are sorted by sequence id, so the merged files do not depend on how the
// corpus was split into tasks.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/ledger.h"
#include "curation/run_layout.h"

namespace ikeer::curation {

// What the ledger's row_json holds for every finished sequence: the public row (manifest or
// rejected) plus the stage trace used for stats (timings live only here and in reports).
// A kept sequence the trim policy cut has no manifest row of its own: its row holds one per
// kept piece (`pieces`), and each becomes a manifest.jsonl line.
nlohmann::json LedgerPayload(const nlohmann::json& row, const nlohmann::json& stage_trace);

// Names `shard` in every sample entry of a kept sequence's row (its own `samples` and its
// pieces'): all samples of a sequence are written to one shard.
void SetSampleShards(nlohmann::json* row, const std::string& shard);

struct TaskStatus {
  int task = 0;
  bool ledger_exists = false;
  int64_t pending = 0;
  int64_t kept = 0;
  int64_t dropped = 0;
  int64_t failed = 0;
  bool complete() const { return ledger_exists && pending == 0; }
};

TaskStatus ReadTaskStatus(const RunLayout& layout, int task);

// Writes OUT/tasks/task-NNN/{manifest.jsonl, rejected.jsonl, stats.json} from the ledger.
void WriteTaskOutputs(const RunLayout& layout, const Ledger& ledger, int task);

struct MergeResult {
  std::vector<TaskStatus> tasks;
  std::vector<int> incomplete;  // tasks with no ledger or pending sequences
  int64_t kept = 0, dropped = 0, failed = 0, pending = 0;
  int64_t samples = 0;
};

// Merges every task's ledger into the global listings (idempotent). When some task is
// incomplete the global files are still written but stats.json says so ("complete": false) and
// the result lists the tasks, so a partial dataset is never silently presented as whole.
MergeResult MergeRun(const RunLayout& layout, int num_tasks);

}  // namespace ikeer::curation
