#include "curation/eval/eval_table.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <unordered_map>

#include "curation/run_layout.h"
#include "io/corpus.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/npy.h"
#include "io/onsets.h"
#include "io/tar_writer.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/metrics/motion_metrics.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::curation {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  json metrics;  // metrics[<stage id>]
};

struct VariantListing {
  std::map<std::string, KeptRow> kept;  // by row key (the piece's key, else the id)
  int64_t kept_count = 0, dropped = 0, failed = 0;
};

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

// A frame-weighted mean that leaves undefined (null / non-finite) values out.
struct WeightedMean {
  double sum = 0.0, weight = 0.0;
  void Add(const json& metrics, const char* name, double w) {
    if (!metrics.contains(name) || !metrics[name].is_number()) return;
    const double v = metrics[name].get<double>();
    if (!std::isfinite(v)) return;
    sum += v * w;
    weight += w;
  }
  double Mean() const { return weight > 0.0 ? sum / weight : kNaN; }
};

// The largest defined value of `name` over the rows (NaN when none).
struct Largest {
  double value = kNaN;
  void Add(const json& metrics, const char* name) {
    if (!metrics.contains(name) || !metrics[name].is_number()) return;
    const double v = metrics[name].get<double>();
    if (std::isnan(v)) return;
    if (std::isnan(value) || v > value) value = v;
  }
};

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

// Positions (T, 3·J) of the SMPL-X joints `joints` over frames [begin, end), pelvis-relative.
Eigen::MatrixXd HumanRelative(const retarget::HumanKeypoints& human, const std::vector<int>& joints,
                              int begin, int end) {
  Eigen::MatrixXd p(end - begin, 3 * static_cast<Eigen::Index>(joints.size()));
  for (int t = begin; t < end; ++t) {
    for (size_t i = 0; i < joints.size(); ++i) {
      p.block<1, 3>(t - begin, 3 * static_cast<Eigen::Index>(i)) =
          (human.position(t, joints[i]) - human.position(t, 0)).transpose();
    }
  }
  return p;
}

// The audio onsets of a sample, in the mode's window (as AlignSequence takes them); nullopt when
// the sequence has no audio (its BC is then undefined, as in the retarget_metrics stage).
std::optional<std::vector<double>> SampleOnsets(const Sequence& seq, int begin, int end,
                                                retarget::BeatMode mode) {
  if (!seq.has_audio || seq.audio.sample_rate <= 0) return std::nullopt;
  const double fps = seq.fps();
  const double rate = seq.audio.sample_rate;
  // The sample's audio span, cut exactly as the encoder cuts its audio.wav; a whole sequence
  // uses the load stage's span as it is.
  const int64_t size = static_cast<int64_t>(seq.audio.samples.size());
  const int64_t a0 = begin == 0 ? 0 : std::min<int64_t>(size, std::llround(begin * rate / fps));
  const int64_t a1 =
      end == seq.frames() ? size : std::min<int64_t>(size, std::llround(end * rate / fps));
  const retarget::AudioWindow w = retarget::AlignAudioWindow(
      std::max<int64_t>(0, a1 - a0), seq.audio.sample_rate, end - begin, fps, mode);
  io::Audio slice;
  slice.sample_rate = seq.audio.sample_rate;
  slice.samples.assign(seq.audio.samples.begin() + a0 + w.begin,
                       seq.audio.samples.begin() + a0 + w.end);
  return io::DetectOnsetTimes(slice);
}

// BC of one sample; NaN when it has no onsets (or no audio) or too few frames to score.
double SampleBc(const Eigen::MatrixXd& positions, const Eigen::VectorXd& mean_speed, double fps,
                const std::optional<std::vector<double>>& onsets, retarget::BeatMode mode) {
  if (!onsets || positions.rows() <= 2 * retarget::AlignMaskFrames(fps)) return kNaN;
  return retarget::BeatConsistency(*onsets,
                                   retarget::MotionBeatTimes(positions, mean_speed, fps, mode));
}

// A sample's audio onsets (nullopt: no audio), from the human pass for the robot passes.
using SampleOnsetMap = std::map<std::string, std::optional<std::vector<double>>>;

void CheckShape(const io::NpyArray& a, int64_t rows, int64_t cols, const std::string& where) {
  if (a.ndim() != 2 || a.shape[0] != rows || a.shape[1] != cols) {
    throw Error(where + ": shape " + a.ShapeString() + ", expected (" + std::to_string(rows) +
                ", " + std::to_string(cols) + ")");
  }
}

// Calls fn(span, positions, fps) for every sample in `by_shard` (shard file -> samples), with
// `positions` (T, 3·K) the pelvis-relative positions of the variant map's metrics.align points
// by the robot's FK of the sample's root_pos / root_quat / dof.
void ForEachRobotSample(
    const EvalVariantRun& run, const std::map<std::string, std::vector<SampleSpan>>& by_shard,
    const std::function<void(const SampleSpan&, const Eigen::MatrixXd&, double)>& fn) {
  const retarget::RobotModel& model = run.robot->model;
  if (!run.map) throw Error("eval: variant " + run.label + " has no keypoint map");
  const std::vector<retarget::AlignPoint> frames = run.map->metrics().align;
  retarget::RobotData<double> data(model);
  const RunLayout layout{run.run_dir};
  for (const auto& [shard, spans] : by_shard) {
    const std::string path = (layout.shards_dir() / shard).string();
    std::unordered_map<std::string, std::string> members;
    for (auto& [name, bytes] : io::ReadTar(path)) members[name] = std::move(bytes);
    for (const SampleSpan& span : spans) {
      const std::string where = path + ": sample " + span.key;
      std::unordered_map<std::string, io::NpyArray> arrays;
      for (const char* member : {"root_pos.npy", "root_quat.npy", "dof.npy"}) {
        auto it = members.find(span.key + "." + member);
        if (it == members.end()) throw Error(where + ": no member " + member);
        arrays.emplace(member, io::ParseNpy(it->second, where + "." + member));
      }
      auto meta_it = members.find(span.key + ".json");
      if (meta_it == members.end()) throw Error(where + ": no member json");
      const json meta = io::ParseJson(meta_it->second, where + ".json");
      const double fps = meta.value("fps", 0.0);
      if (!(fps > 0.0)) throw Error(where + ".json: no positive fps");
      if (meta.value("joint_names", std::vector<std::string>{}) != run.robot->joint_names) {
        throw Error(where + ".json: joint_names differ from robot " + run.robot->name +
                    "'s joints (q order)");
      }
      const int64_t T = span.frames;
      const io::NpyArray& pos = arrays.at("root_pos.npy");
      const io::NpyArray& quat = arrays.at("root_quat.npy");
      const io::NpyArray& dof = arrays.at("dof.npy");
      CheckShape(pos, T, 3, where + ".root_pos.npy");
      CheckShape(quat, T, 4, where + ".root_quat.npy");
      CheckShape(dof, T, model.num_q(), where + ".dof.npy");
      const std::vector<double> p = pos.ToDoubles("root_pos");
      const std::vector<double> r = quat.ToDoubles("root_quat");
      const std::vector<double> q = dof.ToDoubles("dof");
      Eigen::MatrixXd rel(T, 3 * static_cast<Eigen::Index>(frames.size()));
      for (int64_t t = 0; t < T; ++t) {
        const Eigen::Vector3d p_WR(p[3 * t], p[3 * t + 1], p[3 * t + 2]);
        // root_quat is (x, y, z, w); Eigen's constructor takes (w, x, y, z).
        const Eigen::Matrix3d R_WR =
            Eigen::Quaterniond(r[4 * t + 3], r[4 * t], r[4 * t + 1], r[4 * t + 2])
                .normalized()
                .toRotationMatrix();
        const Eigen::Map<const Eigen::VectorXd> q_t(&q[static_cast<size_t>(t * model.num_q())],
                                                    model.num_q());
        retarget::ForwardKinematics(model, p_WR, R_WR, q_t, &data);
        for (size_t i = 0; i < frames.size(); ++i) {
          const Eigen::Vector3d p_WL =
              retarget::TransformPoint(data.X_WB[frames[i].body], frames[i].p_BP);
          rel.block<1, 3>(t, 3 * static_cast<Eigen::Index>(i)) = (p_WL - p_WR).transpose();
        }
      }
      fn(span, rel, fps);
    }
  }
}

}  // namespace

const std::vector<std::string>& EvalMetricKeys() {
  static const std::vector<std::string> keys = {
      "g_mpjpe", "foot_contact_distance", "skating_velocity", "align", "ncc",
      "jerk",    "joint_violation",       "diversity",        "fps"};
  return keys;
}

const std::vector<std::string>& FeasibilityKeys() {
  static const std::vector<std::string> keys = {"penetration_ground_duration",
                                                "penetration_ground_depth",
                                                "penetration_ground_max",
                                                "penetration_self_duration",
                                                "penetration_self_depth",
                                                "penetration_self_max",
                                                "sliding_duration",
                                                "contact_preservation",
                                                "zmp_margin_max",
                                                "zmp_double_support_outside"};
  return keys;
}

const std::vector<std::pair<std::string, std::string>>& EvalUnits() {
  static const std::vector<std::pair<std::string, std::string>> units = {
      {"g_mpjpe", "m"},
      {"foot_contact_distance", "m"},
      {"skating_velocity", "m/s"},
      {"align", "1 (BEAT2 BC)"},
      {"ncc", "1"},
      {"jerk", "m/s^3"},
      {"joint_violation", "rad"},
      {"diversity", "m"},
      {"fps", "frames/s"},
      {"penetration_ground_duration", "1 (fraction of frames)"},
      {"penetration_ground_depth", "m"},
      {"penetration_ground_max", "m"},
      {"penetration_self_duration", "1 (fraction of frames)"},
      {"penetration_self_depth", "m"},
      {"penetration_self_max", "m"},
      {"sliding_duration", "1 (fraction of contact frames)"},
      {"contact_preservation", "1 (fraction of contact frames)"},
      {"zmp_margin_max", "m"},
      {"zmp_double_support_outside", "1 (fraction of double-support frames)"}};
  return units;
}

double EvalRow::Get(const std::string& key) const {
  if (key == "g_mpjpe") return g_mpjpe;
  if (key == "foot_contact_distance") return foot_contact_distance;
  if (key == "skating_velocity") return skating_velocity;
  if (key == "align") return align;
  if (key == "ncc") return ncc;
  if (key == "jerk") return jerk;
  if (key == "joint_violation") return joint_violation;
  if (key == "diversity") return diversity;
  if (key == "fps") return fps;
  if (auto it = feasibility.find(key); it != feasibility.end()) return it->second;
  throw Error("eval: no metric '" + key + "'");
}

EvalTable ComputeEvalTable(const EvalTableInputs& in) {
  if (in.variants.empty()) throw Error("eval: no variants");
  if (!in.load_human) throw Error("eval: no human loader");
  EvalTable table;
  table.align_mode = in.align_mode;

  // ---- which sequences: kept by every variant, cut the same way -------------------------
  std::vector<VariantListing> listings;
  for (const EvalVariantRun& run : in.variants) {
    if (!run.robot) throw Error("eval: variant " + run.label + " has no robot");
    listings.push_back(ReadListing(run));
  }
  // Rows are sequences, or pieces of sequences the trim policy cut (keyed by the piece).
  std::map<std::string, int> kept_by;  // row key -> number of variants keeping it
  for (const VariantListing& l : listings) {
    for (const auto& [key, row] : l.kept) ++kept_by[key];
  }
  std::vector<std::string> scored;                        // row keys, sorted
  std::map<std::string, std::vector<std::string>> by_id;  // sequence id -> its scored rows
  for (const auto& [key, n] : kept_by) {
    if (n < static_cast<int>(listings.size())) {
      ++table.not_kept_by_all;
      continue;
    }
    bool same = true;
    for (size_t v = 1; v < listings.size(); ++v) {
      same = same && SameSamples(listings[0].kept.at(key), listings[v].kept.at(key)) &&
             listings[0].kept.at(key).id == listings[v].kept.at(key).id;
    }
    if (!same) {
      ++table.different_pieces;
      continue;
    }
    scored.push_back(key);
    by_id[listings[0].kept.at(key).id].push_back(key);
  }
  for (const auto& [id, keys] : by_id) table.ids.push_back(id);

  // ---- the human side, and every sample's onsets -----------------------------------------
  std::map<std::string, io::SequenceRef> refs;
  Check(in.corpus != nullptr, "eval: no corpus to read the human source from");
  for (const io::SequenceRef& r : in.corpus->sequences()) {
    refs.emplace(r.id, r);
  }
  std::vector<int> human_upper(retarget::kUpperBodyJoints.begin(),
                               retarget::kUpperBodyJoints.end());
  // The like-for-like human joints: those the first variant's links stand for.
  std::vector<int> human_links;
  if (!in.variants.front().map)
    throw Error("eval: variant " + in.variants.front().label + " has no keypoint map");
  for (const retarget::AlignPoint& a : in.variants.front().map->metrics().align) {
    human_links.push_back(a.human_joint);
  }
  Eigen::VectorXd speed_upper(human_upper.size());
  for (size_t i = 0; i < human_upper.size(); ++i) {
    speed_upper(i) = retarget::kBeat2MeanJointSpeed[human_upper[i]];
  }
  // Visits every scored sample of the human source: fn(row, span, seq, begin, end) with the
  // sample's frames [begin, end) of the decoded source `seq`.
  const auto for_each_human_sample = [&](const std::function<void(const KeptRow&, const SampleSpan&,
                                                                  const Sequence&, int, int)>& fn) {
    for (const auto& [id, keys] : by_id) {
      auto ref = refs.find(id);
      if (ref == refs.end()) {
        throw Error(in.corpus_root + ": sequence " + id + " (kept by every variant) is not there");
      }
      const Sequence seq = in.load_human(ref->second);
      if (!seq.human) throw Error("eval: no human keypoints for sequence " + id);
      for (const std::string& key : keys) {
        const KeptRow& row = listings[0].kept.at(key);
        for (const SampleSpan& span : row.samples) {
          // Sample spans are in source frames.
          const int begin = static_cast<int>(span.offset);
          const int end = static_cast<int>(span.offset + span.frames);
          if (begin < 0 || end > seq.frames()) {
            throw Error("eval: sample " + span.key + " spans frames [" + std::to_string(begin) +
                        ", " + std::to_string(end) + "), outside the " +
                        std::to_string(seq.frames()) + " frames of its source");
          }
          fn(row, span, seq, begin, end);
        }
      }
    }
  };
  // Pass 1: onsets, the code of record's BC, diversity, and the 7 joints' mean speed.
  retarget::AlignAccumulator human_align;
  retarget::L1DiversityAccumulator human_diversity;
  retarget::MeanSpeedAccumulator human_speed;
  WeightedMean human_ncc;
  SampleOnsetMap onsets;  // by sample key
  for_each_human_sample(
      [&](const KeptRow& row, const SampleSpan& span, const Sequence& seq, int begin, int end) {
        const double fps = seq.fps();
        if (span.key == row.samples.front().key) {  // once per row
          human_ncc.Add(row.metrics, "ncc_human", static_cast<double>(row.frames));
        }
        const auto& sample_onsets = onsets[span.key] = SampleOnsets(seq, begin, end, in.align_mode);
        const Eigen::MatrixXd upper = HumanRelative(*seq.human, human_upper, begin, end);
        const Eigen::MatrixXd links = HumanRelative(*seq.human, human_links, begin, end);
        human_align.Add(SampleBc(upper, speed_upper, fps, sample_onsets, in.align_mode),
                        end - begin, fps);
        if (links.rows() >= 2) human_speed.Add(links, fps);
        human_diversity.Add(links);
        ++table.samples;
        table.frames += span.frames;
        if (table.fps == 0) table.fps = fps;
      });
  // Pass 2: the 7 joints scored like the robot links (their own corpus mean speed).
  retarget::AlignAccumulator human_links_align;
  if (human_speed.frames() > 0 && (human_speed.Mean().array() > 0.0).all()) {
    const Eigen::VectorXd mean_speed = human_speed.Mean();
    for_each_human_sample(
        [&](const KeptRow&, const SampleSpan& span, const Sequence& seq, int begin, int end) {
          const Eigen::MatrixXd links = HumanRelative(*seq.human, human_links, begin, end);
          human_links_align.Add(
              SampleBc(links, mean_speed, seq.fps(), onsets.at(span.key), in.align_mode),
              end - begin, seq.fps());
        });
  }
  table.human.align = human_align.Corpus();
  table.human.align_links = human_links_align.Corpus();
  table.human.align_scored = human_align.sequences();
  table.human.align_skipped = human_align.skipped();
  table.human.diversity = human_diversity.Corpus();
  table.human.ncc = human_ncc.Mean();

  // ---- each variant: manifest means, then the two passes over its samples ---------------
  for (size_t v = 0; v < in.variants.size(); ++v) {
    const EvalVariantRun& run = in.variants[v];
    const VariantListing& listing = listings[v];
    EvalRow row;
    row.label = run.label;
    row.kept = listing.kept_count;
    row.dropped = listing.dropped;
    row.failed = listing.failed;
    WeightedMean mpjpe, contact, skating, jerk, ncc, violation;
    std::map<std::string, std::vector<SampleSpan>> by_shard;
    for (const std::string& key : scored) {
      const KeptRow& kept = listing.kept.at(key);
      const double w = static_cast<double>(kept.frames);
      mpjpe.Add(kept.metrics, "g_mpjpe_m", w);
      contact.Add(kept.metrics, "foot_contact_m", w);
      skating.Add(kept.metrics, "skating_mps", w);
      jerk.Add(kept.metrics, "jerk_mps3", w);
      ncc.Add(kept.metrics, "ncc_robot", w);
      violation.Add(kept.metrics, "joint_violation_mean_rad", w);
      for (const SampleSpan& span : kept.samples) {
        if (span.shard.empty()) {
          throw Error((run.run_dir / "manifest.jsonl").string() + ": sample " + span.key +
                      " is in no shard (the job wrote no robot trajectory)");
        }
        by_shard[span.shard].push_back(span);
      }
    }
    row.g_mpjpe = mpjpe.Mean();
    row.foot_contact_distance = contact.Mean();
    row.skating_velocity = skating.Mean();
    row.jerk = jerk.Mean();
    row.ncc = ncc.Mean();
    row.joint_violation = violation.Mean();
    row.feasibility = FeasibilityColumns(listing, scored);

    // Pass 1: this variant's per-link mean speed over the scored samples, and the diversity.
    retarget::MeanSpeedAccumulator speed;
    retarget::L1DiversityAccumulator diversity;
    ForEachRobotSample(run, by_shard,
                       [&](const SampleSpan&, const Eigen::MatrixXd& rel, double fps) {
                         if (rel.rows() >= 2) speed.Add(rel, fps);
                         diversity.Add(rel);
                       });
    row.diversity = diversity.Corpus();
    // Pass 2: BC with that normaliser (left NaN if some link never moves: no beats defined).
    retarget::AlignAccumulator align;
    if (speed.frames() > 0) {
      const Eigen::VectorXd mean_speed = speed.Mean();
      if ((mean_speed.array() > 0.0).all()) {
        ForEachRobotSample(
            run, by_shard, [&](const SampleSpan& span, const Eigen::MatrixXd& rel, double fps) {
              align.Add(SampleBc(rel, mean_speed, fps, onsets.at(span.key), in.align_mode),
                        static_cast<int>(rel.rows()), fps);
            });
      }
    }
    row.align = align.Corpus();
    row.align_scored = align.sequences();
    row.align_skipped = align.skipped();
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace ikeer::curation
