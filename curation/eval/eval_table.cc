#include "curation/eval/eval_table.h"

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "curation/eval/eval_listing.h"
#include "curation/eval/eval_motion.h"
#include "io/corpus.h"
#include "io/error.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/metrics/motion_metrics.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {

namespace {

// A sample's audio onsets (nullopt: no audio), from the human pass for the robot passes.
using SampleOnsetMap = std::map<std::string, std::optional<std::vector<double>>>;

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
