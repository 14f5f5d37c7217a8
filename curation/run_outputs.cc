#include "curation/run_outputs.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include "curation/run_info.h"
#include "io/atomic_file.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

// Per-stage counters, mergeable by addition (DataTrove's stats idea).
struct StageStats {
  int64_t in = 0, kept = 0, failed = 0;
  std::map<std::string, int64_t> dropped;  // reason -> count
  std::map<std::string, int64_t> failed_reasons;
  std::map<std::string, int64_t> trimmed;  // reason -> cuts
  double seconds = 0;
};

// What the trim policy did, over the sequences it cut (rows with a `trim` summary).
struct TrimStats {
  struct Reason {
    int64_t cuts = 0, sequences = 0, frames_cut = 0;
    double seconds_cut = 0;
  };
  int64_t sequences = 0, sequences_kept = 0, sequences_rejected = 0;
  int64_t pieces_kept = 0, pieces_dropped = 0, pieces_failed = 0;
  int64_t frames_cut = 0;
  double seconds_cut = 0;
  std::map<std::string, Reason> cut_reasons;        // "stage/reason" of the cuts
  std::map<std::string, int64_t> piece_rejections;  // "stage/reason" of the dropped pieces

  void Add(const json& summary, bool kept) {
    ++sequences;
    ++(kept ? sequences_kept : sequences_rejected);
    const json& pieces = summary.value("pieces", json::object());
    pieces_kept += pieces.value("kept", int64_t{0});
    pieces_dropped += pieces.value("dropped", int64_t{0});
    pieces_failed += pieces.value("failed", int64_t{0});
    frames_cut += summary.value("frames_cut", int64_t{0});
    seconds_cut += summary.value("seconds_cut", 0.0);
    const double fps = summary.value("fps", 30.0);
    std::set<std::string> seen;
    for (const json& c : summary.value("cuts", json::array())) {
      const std::string key = c.value("stage", "") + "/" + c.value("reason", "");
      Reason& r = cut_reasons[key];
      ++r.cuts;
      if (seen.insert(key).second) ++r.sequences;
      const int64_t n = c.value("frames_cut", int64_t{0});
      r.frames_cut += n;
      r.seconds_cut += fps > 0 ? static_cast<double>(n) / fps : 0.0;
    }
    for (const json& p : summary.value("rejected_pieces", json::array())) {
      ++piece_rejections[p.value("stage", "") + "/" + p.value("reason", "")];
    }
  }

  json ToJson() const {
    json reasons = json::object();
    for (const auto& [key, r] : cut_reasons) {
      reasons[key] = {{"cuts", r.cuts},
                      {"sequences", r.sequences},
                      {"frames_cut", r.frames_cut},
                      {"seconds_cut", r.seconds_cut}};
    }
    return {
        {"sequences", sequences},
        {"sequences_kept", sequences_kept},
        {"sequences_rejected", sequences_rejected},
        {"pieces", {{"kept", pieces_kept}, {"dropped", pieces_dropped}, {"failed", pieces_failed}}},
        {"frames_cut", frames_cut},
        {"seconds_cut", seconds_cut},
        {"cut_reasons", reasons},
        {"piece_rejections", piece_rejections}};
  }
};

struct Accumulator {
  std::vector<std::string> stage_order;
  std::map<std::string, StageStats> stages;
  std::map<std::string, int64_t> drop_reasons;  // "stage/reason" -> count
  int64_t kept = 0, dropped = 0, failed = 0, pending = 0, frames_in = 0, frames_kept = 0;
  int64_t samples = 0;
  double kept_seconds = 0;
  bool trim_policy = false;  // the run used the trim policy: its stats are written
  TrimStats trim;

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
      if (decision == "trim") ++s.trimmed[t.value("reason", "")];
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
      if (trim_policy) st.back()["trimmed"] = s.trimmed;
    }
    out["stages"] = st;
    out["drop_reasons"] = drop_reasons;
    if (trim_policy) out["trim"] = trim.ToJson();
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
    if (public_row.contains("trim")) {
      acc->trim_policy = true;
      acc->trim.Add(public_row["trim"], row.state == SequenceState::kKept);
    }
    if (row.state == SequenceState::kKept) {
      ++acc->kept;
      // A trimmed sequence stands for one manifest row per kept piece.
      std::vector<const json*> rows;
      if (public_row.contains("pieces")) {
        for (const json& p : public_row["pieces"]) rows.push_back(&p);
      } else {
        rows.push_back(&public_row);
      }
      for (const json* r : rows) {
        acc->frames_kept += r == &public_row ? row.frames : r->value("frames", int64_t{0});
        acc->kept_seconds += r->value("duration_s", 0.0);
        if (manifest) manifest->push_back(r->dump());
        if (!r->contains("samples")) continue;
        for (const json& s : (*r)["samples"]) {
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

// Whether run.json's config has the trim policy on (a folder without run.json: no).
bool UsesTrimPolicy(const RunLayout& layout) {
  return IsRunFolder(layout) && ReadRunInfo(layout).UsesTrimPolicy();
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

void SetSampleShards(json* row, const std::string& shard) {
  auto name = [&shard](json& r) {
    if (!r.contains("samples")) return;
    for (json& s : r["samples"]) s["shard"] = shard;
  };
  name(*row);
  if (row->contains("pieces")) {
    for (json& p : (*row)["pieces"]) name(p);
  }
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
  acc.trim_policy = UsesTrimPolicy(layout);
  std::vector<std::string> manifest, rejected;
  Accumulate(ledger, &acc, &manifest, &rejected, nullptr);
  const auto dir = layout.task_dir(task);
  io::WriteFileAtomically(dir / "manifest.jsonl", JoinLines(manifest));
  io::WriteFileAtomically(dir / "rejected.jsonl", JoinLines(rejected));
  json stats = acc.ToJson();
  stats["task"] = task;
  stats["complete"] = acc.pending == 0;
  io::WriteFileAtomically(dir / "stats.json", stats.dump(2) + "\n");
}

MergeResult MergeRun(const RunLayout& layout, int num_tasks) {
  MergeResult result;
  Accumulator acc;
  acc.trim_policy = UsesTrimPolicy(layout);
  // Rows from all tasks, then sorted by id: the merged files do not depend on the task split.
  // Manifest rows: (id, frame_offset, text), so the pieces of a sequence stay in time order.
  std::vector<std::tuple<std::string, int64_t, std::string>> manifest_rows;
  std::vector<std::pair<std::string, std::string>> rejected_rows;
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
    for (auto& m : manifest) {
      const json row = json::parse(m);
      manifest_rows.emplace_back(row.value("id", ""), row.value("frame_offset", int64_t{0}), m);
    }
    for (auto& r : rejected) rejected_rows.emplace_back(json::parse(r).value("id", ""), r);
  }
  std::sort(manifest_rows.begin(), manifest_rows.end());
  std::sort(rejected_rows.begin(), rejected_rows.end());
  std::string manifest_text, rejected_text;
  for (auto& [id, offset, row] : manifest_rows) manifest_text += row + "\n";
  for (auto& [id, row] : rejected_rows) rejected_text += row + "\n";
  io::WriteFileAtomically(layout.root / "manifest.jsonl", manifest_text);
  io::WriteFileAtomically(layout.root / "rejected.jsonl", rejected_text);

  json stats = acc.ToJson();
  stats["num_tasks"] = num_tasks;
  stats["complete"] = result.incomplete.empty();
  stats["incomplete_tasks"] = result.incomplete;
  io::WriteFileAtomically(layout.root / "stats.json", stats.dump(2) + "\n");

  for (const auto& [split, by_shard] : shards) {
    json list = json::array();
    for (const auto& [shard, n] : by_shard) {
      list.push_back({{"url", "shards/" + shard}, {"nsamples", n}});
    }
    json index = {{"__kind__", "wids-shard-index-v1"},
                  {"wids_version", 1},
                  {"name", split},
                  {"shardlist", list}};
    io::WriteFileAtomically(layout.index(split), index.dump(2) + "\n");
  }
  result.kept = acc.kept;
  result.dropped = acc.dropped;
  result.failed = acc.failed;
  result.pending = acc.pending;
  result.samples = acc.samples;
  return result;
}

}  // namespace ikeer::curation
