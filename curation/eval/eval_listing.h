// What `ikeer eval` reads from a variant's finished run folder (eval_table.h): its counts
// (stats.json) and its kept rows (manifest.jsonl) — each a kept sequence or a kept piece, with
// its samples and its retarget_metrics values — and the table's means over those values.
// Internal to the evaluation table.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/eval/eval_table.h"

namespace ikeer::curation {

inline constexpr double kEvalNaN = std::numeric_limits<double>::quiet_NaN();

// One sample of a kept sequence, as its manifest row lists it.
struct SampleSpan {
  std::string key;
  int64_t offset = 0;
  int64_t frames = 0;
  std::string shard;  // file name under OUT/shards ("" when the job wrote none)
  bool SameSpan(const SampleSpan& o) const {
    return key == o.key && offset == o.offset && frames == o.frames;
  }
};

// One manifest row: a kept sequence, or one kept piece of a sequence the trim policy cut (then
// several rows share the id and each has its own `key`).
struct KeptRow {
  std::string id;
  int64_t frames = 0;
  std::vector<SampleSpan> samples;
  nlohmann::json metrics;  // metrics[<stage id>]
};

struct VariantListing {
  std::map<std::string, KeptRow> kept;  // by row key (the piece's key, else the id)
  int64_t kept_count = 0, dropped = 0, failed = 0;
};

// Reads a merged, complete run of `run`: Error naming stats.json when the run is incomplete,
// and "<manifest>:<line>: ..." when a row lacks id, frames, samples or the metrics of
// run.metrics_stage, or a row key repeats.
VariantListing ReadListing(const EvalVariantRun& run);

// Both rows were cut into the same samples (keys and frame spans).
bool SameSamples(const KeptRow& a, const KeptRow& b);

// A frame-weighted mean that leaves undefined (null / non-finite) values out.
struct WeightedMean {
  double sum = 0.0, weight = 0.0;
  void Add(const nlohmann::json& metrics, const char* name, double w) {
    if (!metrics.contains(name) || !metrics[name].is_number()) return;
    const double v = metrics[name].get<double>();
    if (!std::isfinite(v)) return;
    sum += v * w;
    weight += w;
  }
  double Mean() const { return weight > 0.0 ? sum / weight : kEvalNaN; }
};

// The feasibility table of one variant (eval_table.h) from its retarget_metrics values.
std::map<std::string, double> FeasibilityColumns(const VariantListing& listing,
                                                 const std::vector<std::string>& scored);

}  // namespace ikeer::curation
