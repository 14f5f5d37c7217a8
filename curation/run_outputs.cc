#include "curation/run_outputs.h"

#include <filesystem>
#include <map>
#include <sstream>

#include "io/error.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

// Per-stage counters, mergeable by addition (DataTrove's stats idea).
struct StageStats {
  int64_t in = 0, kept = 0, failed = 0;
  std::map<std::string, int64_t> dropped;  // reason -> count
  std::map<std::string, int64_t> failed_reasons;
  double seconds = 0;
};

struct Accumulator {
  std::vector<std::string> stage_order;
  std::map<std::string, StageStats> stages;
  std::map<std::string, int64_t> drop_reasons;  // "stage/reason" -> count
  int64_t kept = 0, dropped = 0, failed = 0, pending = 0, frames_in = 0, frames_kept = 0;
  int64_t samples = 0;
  double kept_seconds = 0;

  void AddTrace(const json& trace) {
    for (const json& t : trace) {
      const std::string stage = t.value("stage", "");
      if (!stages.count(stage)) stage_order.push_back(stage);
      StageStats& s = stages[stage];
      ++s.in;
      s.seconds += t.value("seconds", 0.0);
      const std::string decision = t.value("decision", "keep");
      if (decision == "keep") ++s.kept;
      if (decision == "drop") ++s.dropped[t.value("reason", "")];
      if (decision == "fail") {
        ++s.failed;
        ++s.failed_reasons[t.value("reason", "")];
      }
    }
  }

  json ToJson() const {
    json out;
    out["sequences"] = {{"kept", kept},
                        {"dropped", dropped},
                        {"failed", failed},
                        {"pending", pending},
                        {"total", kept + dropped + failed + pending}};
    out["frames"] = {{"in", frames_in}, {"kept", frames_kept}};
    out["samples"] = samples;
    out["kept_hours"] = kept_seconds / 3600.0;
    json st = json::array();
    for (const std::string& name : stage_order) {
      const StageStats& s = stages.at(name);
      st.push_back({{"stage", name},
                    {"in", s.in},
                    {"kept", s.kept},
                    {"dropped", s.dropped},
                    {"failed", s.failed},
                    {"failed_reasons", s.failed_reasons},
                    {"seconds", s.seconds}});
    }
    out["stages"] = st;
    out["drop_reasons"] = drop_reasons;
    return out;
  }
};

void Accumulate(const Ledger& ledger, Accumulator* acc, std::vector<std::string>* manifest,
                std::vector<std::string>* rejected,
                std::map<std::string, std::map<std::string, int64_t>>* shards) {
  ledger.ForEachRow([&](const LedgerRow& row) {
    if (row.state == SequenceState::kPending) {
      ++acc->pending;
      return;
    }
    json payload = row.row_json.empty() ? json::object() : json::parse(row.row_json);
    const json& public_row = payload.contains("row") ? payload["row"] : payload;
    if (payload.contains("trace")) acc->AddTrace(payload["trace"]);
    acc->frames_in += row.frames;
    if (row.state == SequenceState::kKept) {
      ++acc->kept;
      acc->frames_kept += row.frames;
      acc->kept_seconds += public_row.value("duration_s", 0.0);
      if (manifest) manifest->push_back(public_row.dump());
      if (public_row.contains("samples")) {
        for (const json& s : public_row["samples"]) {
          if (!s.contains("shard")) continue;
          ++acc->samples;
          if (shards) ++(*shards)[row.split][s["shard"].get<std::string>()];
        }
      }
    } else {
      if (row.state == SequenceState::kDropped) ++acc->dropped;
      if (row.state == SequenceState::kFailed) ++acc->failed;
      ++acc->drop_reasons[row.stage + "/" + row.reason];
      if (rejected) rejected->push_back(public_row.dump());
    }
  });
}

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

}  // namespace

json LedgerPayload(const json& row, const json& stage_trace) {
  return {{"row", row}, {"trace", stage_trace}};
}

TaskStatus ReadTaskStatus(const RunLayout& layout, int task) {
  TaskStatus s;
  s.task = task;
  if (!std::filesystem::exists(layout.ledger(task))) return s;
  s.ledger_exists = true;
  LedgerOptions opts;
  opts.read_only = true;
  Ledger ledger(layout.ledger(task), opts);
  for (const auto& [state, n] : ledger.CountsByState()) {
    if (state == SequenceState::kPending) s.pending = n;
    if (state == SequenceState::kKept) s.kept = n;
    if (state == SequenceState::kDropped) s.dropped = n;
    if (state == SequenceState::kFailed) s.failed = n;
  }
  return s;
}

void WriteTaskOutputs(const RunLayout& layout, const Ledger& ledger, int task) {
  Accumulator acc;
  std::vector<std::string> manifest, rejected;
  Accumulate(ledger, &acc, &manifest, &rejected, nullptr);
  const auto dir = layout.task_dir(task);
  WriteFileAtomic(dir / "manifest.jsonl", JoinLines(manifest));
  WriteFileAtomic(dir / "rejected.jsonl", JoinLines(rejected));
  json stats = acc.ToJson();
  stats["task"] = task;
  stats["complete"] = acc.pending == 0;
  WriteFileAtomic(dir / "stats.json", stats.dump(2) + "\n");
}

MergeResult MergeRun(const RunLayout& layout, int num_tasks) {
  MergeResult result;
  Accumulator acc;
  // Rows from all tasks, then sorted by id: the merged files do not depend on the task split.
  std::vector<std::pair<std::string, std::string>> manifest_rows, rejected_rows;
  std::map<std::string, std::map<std::string, int64_t>> shards;
  for (int task = 0; task < num_tasks; ++task) {
    TaskStatus st = ReadTaskStatus(layout, task);
    result.tasks.push_back(st);
    if (!st.complete()) result.incomplete.push_back(task);
    if (!st.ledger_exists) continue;
    LedgerOptions opts;
    opts.read_only = true;
    Ledger ledger(layout.ledger(task), opts);
    std::vector<std::string> manifest, rejected;
    Accumulate(ledger, &acc, &manifest, &rejected, &shards);
    for (auto& m : manifest) manifest_rows.emplace_back(json::parse(m).value("id", ""), m);
    for (auto& r : rejected) rejected_rows.emplace_back(json::parse(r).value("id", ""), r);
  }
  std::sort(manifest_rows.begin(), manifest_rows.end());
  std::sort(rejected_rows.begin(), rejected_rows.end());
  std::string manifest_text, rejected_text;
  for (auto& [id, row] : manifest_rows) manifest_text += row + "\n";
  for (auto& [id, row] : rejected_rows) rejected_text += row + "\n";
  WriteFileAtomic(layout.root / "manifest.jsonl", manifest_text);
  WriteFileAtomic(layout.root / "rejected.jsonl", rejected_text);

  json stats = acc.ToJson();
  stats["num_tasks"] = num_tasks;
  stats["complete"] = result.incomplete.empty();
  stats["incomplete_tasks"] = result.incomplete;
  WriteFileAtomic(layout.root / "stats.json", stats.dump(2) + "\n");

  for (const auto& [split, by_shard] : shards) {
    json list = json::array();
    for (const auto& [shard, n] : by_shard) {
      list.push_back({{"url", "shards/" + shard}, {"nsamples", n}});
    }
    json index = {{"__kind__", "wids-shard-index-v1"},
                  {"wids_version", 1},
                  {"name", split},
                  {"shardlist", list}};
    WriteFileAtomic(layout.index(split), index.dump(2) + "\n");
  }
  result.kept = acc.kept;
  result.dropped = acc.dropped;
  result.failed = acc.failed;
  result.pending = acc.pending;
  result.samples = acc.samples;
  return result;
}

}  // namespace ikeer::curation
