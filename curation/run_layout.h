// Where a run keeps its files inside the output folder, in one place.
//
//   OUT/run.json                             what the run is (config/robot hashes, version, tasks)
//   OUT/shards/{split}-{task:03d}-{shard:05d}.tar   WebDataset shards
//   OUT/ledger/task-{task:03d}.sqlite        per-task ledger: the source of truth for resume
//   OUT/tasks/task-{task:03d}/               per-task manifest.jsonl, rejected.jsonl, stats.json
//   OUT/reports/<id>.json                    every sequence's stage-by-stage report
//   OUT/logs/task-{task:03d}.log             the run log
//   OUT/manifest.jsonl, rejected.jsonl, stats.json, {split}.index.json, report.html
//                                            the merged, global view (written by merge)
#pragma once

#include <filesystem>
#include <string>

namespace ikeer::curation {

struct RunLayout {
  std::filesystem::path root;

  std::filesystem::path run_json() const { return root / "run.json"; }
  std::filesystem::path shards_dir() const { return root / "shards"; }
  std::filesystem::path ledger_dir() const { return root / "ledger"; }
  std::filesystem::path ledger(int task) const;
  std::filesystem::path task_dir(int task) const;
  std::filesystem::path reports_dir() const { return root / "reports"; }
  std::filesystem::path report(const std::string& id) const {
    return reports_dir() / (id + ".json");
  }
  std::filesystem::path logs_dir() const { return root / "logs"; }
  std::filesystem::path log(int task) const;
  std::filesystem::path index(const std::string& split) const {
    return root / (split + ".index.json");
  }
  std::filesystem::path gmr_dir() const { return root / "gmr"; }

  // True when task `task` has left committed work here: a finished shard of the task in
  // shards/ or its listings folder. A run that finds such outputs but no intact ledger must not
  // start the task over silently (see Ledger's LedgerOptions::expect_existing).
  bool HasCommittedOutputs(int task) const;
};

// Creates the output folder (with its parents) and checks that this process can create files
// in it. Throws Error naming the folder and the system's reason ("Permission denied",
// "Read-only file system", "Not a directory", "No space left on device"); the runner reports it
// as a configuration error of output.dir / --out, before any work.
void PrepareOutputDir(const std::filesystem::path& root);

std::string TaskName(int task);  // "task-007"

}  // namespace ikeer::curation
