#include "curation/eval/eval_listing.h"

#include <cmath>
#include <filesystem>

#include "curation/run_layout.h"
#include "io/error.h"
#include "io/json_file.h"

namespace ikeer::curation {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A merged run's file: its absence most likely means the run is not merged or not complete.
json ReadRunFile(const fs::path& path) {
  if (!fs::exists(path)) {
    throw Error(path.string() + ": cannot read (is the run merged and complete?)");
  }
  return io::ReadJsonFile(path);
}

int64_t CountOf(const json& stats, const char* key) {
  const json& seq = stats.contains("sequences") ? stats["sequences"] : json::object();
  return seq.contains(key) && seq[key].is_number_integer() ? seq[key].get<int64_t>() : 0;
}

// The largest defined value of `name` over the rows (NaN when none).
struct Largest {
  double value = kEvalNaN;
  void Add(const json& metrics, const char* name) {
    if (!metrics.contains(name) || !metrics[name].is_number()) return;
    const double v = metrics[name].get<double>();
    if (std::isnan(v)) return;
    if (std::isnan(value) || v > value) value = v;
  }
};

}  // namespace

VariantListing ReadListing(const EvalVariantRun& run) {
  const RunLayout layout{run.run_dir};
  const fs::path stats_path = layout.root / "stats.json";
  const json stats = ReadRunFile(stats_path);
  if (!stats.value("complete", false) || CountOf(stats, "pending") > 0) {
    throw Error(stats_path.string() + ": the run of variant '" + run.label + "' is incomplete (" +
                std::to_string(CountOf(stats, "pending")) +
                " pending); run the evaluation again to resume it");
  }
  VariantListing listing;
  listing.kept_count = CountOf(stats, "kept");
  listing.dropped = CountOf(stats, "dropped");
  listing.failed = CountOf(stats, "failed");

  const fs::path manifest = layout.root / "manifest.jsonl";
  if (!fs::exists(manifest)) {
    throw Error(manifest.string() + ": cannot read the manifest of variant " + run.label);
  }
  for (const io::JsonLine& line : io::ReadJsonLines(manifest)) {
    const json& row = line.value;
    const std::string& where = line.where;
    if (!row.contains("id") || !row["id"].is_string() || !row.contains("frames") ||
        !row["frames"].is_number_integer() || !row.contains("samples") ||
        !row["samples"].is_array() || !row.contains("metrics") || !row["metrics"].is_object()) {
      throw Error(where + ": a manifest row needs id, frames, samples and metrics");
    }
    KeptRow kept;
    kept.id = row["id"].get<std::string>();
    kept.frames = row["frames"].get<int64_t>();
    for (const json& s : row["samples"]) {
      SampleSpan span;
      span.key = s.value("key", "");
      span.offset = s.value("frame_offset", int64_t{0});
      span.frames = s.value("frames", int64_t{0});
      span.shard = s.value("shard", "");
      if (span.key.empty() || span.frames <= 0) {
        throw Error(where + ": a sample without key or frames");
      }
      kept.samples.push_back(std::move(span));
    }
    if (!row["metrics"].contains(run.metrics_stage)) {
      throw Error(where + ": sequence " + kept.id + " has no metrics of stage '" +
                  run.metrics_stage + "'");
    }
    kept.metrics = row["metrics"][run.metrics_stage];
    const std::string key =
        row.contains("key") && row["key"].is_string() ? row["key"].get<std::string>() : kept.id;
    if (!listing.kept.emplace(key, std::move(kept)).second) {
      throw Error(where + ": a second row for " + key);
    }
  }
  return listing;
}

bool SameSamples(const KeptRow& a, const KeptRow& b) {
  if (a.samples.size() != b.samples.size()) return false;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    if (!a.samples[i].SameSpan(b.samples[i])) return false;
  }
  return true;
}

// The feasibility table of one variant (eval_table.h) from its retarget_metrics values.
std::map<std::string, double> FeasibilityColumns(const VariantListing& listing,
                                                 const std::vector<std::string>& scored) {
  std::map<std::string, double> out;
  for (const char* kind : {"ground", "self"}) {
    const std::string p = std::string("penetration_") + kind;
    WeightedMean duration, depth;
    Largest largest;
    for (const std::string& key : scored) {
      const KeptRow& kept = listing.kept.at(key);
      const double w = static_cast<double>(kept.frames);
      duration.Add(kept.metrics, (p + "_frac").c_str(), w);
      const json& frac = kept.metrics.contains(p + "_frac") ? kept.metrics[p + "_frac"] : json();
      if (frac.is_number() && frac.get<double>() > 0.0) {
        depth.Add(kept.metrics, (p + "_depth_m").c_str(), frac.get<double>() * w);
      }
      largest.Add(kept.metrics, (p + "_max_m").c_str());
    }
    out[p + "_duration"] = duration.Mean();
    // No penetrating frame at all: the mean depth is undefined, not 0.
    out[p + "_depth"] = depth.Mean();
    out[p + "_max"] = largest.value;
  }
  WeightedMean sliding, preservation, double_support;
  Largest zmp;
  for (const std::string& key : scored) {
    const KeptRow& kept = listing.kept.at(key);
    const double w = static_cast<double>(kept.frames);
    sliding.Add(kept.metrics, "sliding_frac", w);
    preservation.Add(kept.metrics, "contact_preservation", w);
    zmp.Add(kept.metrics, "zmp_margin_max_m");
    double_support.Add(kept.metrics, "zmp_double_support_outside_frac", w);
  }
  out["sliding_duration"] = sliding.Mean();
  out["contact_preservation"] = preservation.Mean();
  out["zmp_margin_max"] = zmp.value;
  out["zmp_double_support_outside"] = double_support.Mean();
  return out;
}

}  // namespace ikeer::curation
