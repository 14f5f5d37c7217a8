// The retargeting comparison table of `ikeer eval` (the IK-EER paper's "Retargeting
// Experiment", method.md, plus NCC, jerk, joint violation and diversity), computed from the
// finished run folders of the variants.
//
// Which sequences: only those kept by *every* variant, with the same samples (keys and frame
// spans) in each, enter the table, so every row of it is scored on the same frames. The unit is
// a manifest row: a kept sequence, or, for a sequence the trim policy cut, each kept piece (its
// own row and key; per-row metrics are then the piece's). Rows kept by some variants only, or
// cut into different samples, are counted (not_kept_by_all, different_pieces) and left out.
//
// How each column is computed (metrics.md; units in EvalUnits()):
//   g_mpjpe, foot_contact_distance, skating_velocity, jerk, ncc, joint_violation
//       the per-sequence values of the variant's retarget_metrics stage (manifest.jsonl:
//       g_mpjpe_m, foot_contact_m, skating_mps, jerk_mps3, ncc_robot, joint_violation_mean_rad;
//       retarget/stages/retarget_metrics_stage.h has their keypoint sets and thresholds),
//       averaged over the sequences weighted by their frame counts. A sequence whose value is
//       undefined (null: e.g. skating when the robot feet never touch the ground) is left out
//       of that column's mean; a column with no defined value is NaN (null in JSON), never 0.
//   align
//       BEAT2 BC (retarget/metrics/align_bc.h) of the robot links standing for the upper-body
//       joints U (the variant's keypoint map, metrics.align; the G1's: torso_link <- spine3,
//       shoulder_yaw <- shoulders, elbow <- elbows, wrist_yaw <- wrists), pelvis-relative,
//       recomputed from the shard samples (root_pos, root_quat, dof: float32) by the robot's FK, in
//       two passes as metrics.md defines it: pass 1 takes each link's mean speed over every frame
//       of every scored sample of *this variant* (the corpus being scored; MeanSpeedAccumulator),
//       pass 2 normalises by it, finds the beats and scores them against the audio onsets. Corpus
//       BC = Σ BC_seq·(T − 2M) / Σ (T − 2M) over the samples (AlignAccumulator; samples of T <= 2M
//       or without audio onsets are skipped and counted). NaN if some link never moves (its mean
//       speed is 0).
//   diversity
//       L1 diversity Σ S / Σ T (metrics.md) of the same pelvis-relative link positions from
//       the shard samples.
//   the feasibility table (FeasibilityKeys(); OmniRetarget / holosoma, filters/
//   feasibility_metrics.h), from the same retarget_metrics values:
//       penetration_{ground,self}_duration  frame-weighted mean of penetration_*_frac: the
//                                    fraction of all scored frames deeper than 1 cm
//       penetration_{ground,self}_depth     mean depth over those penetrating frames (each
//                                    sequence's penetration_*_depth_m weighted by its
//                                    penetrating frames), as holosoma pools per-frame maxima
//       penetration_{ground,self}_max       the largest penetration_*_max_m
//       sliding_duration, contact_preservation  frame-weighted means of sliding_frac and
//                                    contact_preservation
//       zmp_margin_max                      the largest zmp_margin_max_m (m outside the support
//                                    polygon; <= 0: the ZMP stayed inside everywhere)
//       zmp_double_support_outside          frame-weighted mean of zmp_double_support_outside_frac
//   human (the source, one row for all variants: the reference retargeting should approach)
//       align: BC of the 13 upper-body joints U with BEAT2's mean joint speeds (the code of
//       record, HumanAlign); align_links: the like-for-like figure, BC of the joints the
//       first variant's robot links stand for, each normalised by its own mean speed over the
//       scored samples (two passes, exactly as the robot rows); diversity: L1 diversity of those
//       joints; ncc: the frame-weighted ncc_human of the first variant's manifest. Human motion and
//       audio come from the corpus through the first variant's `load` and `human_fk` stages
//       (each sequence is decoded once per pass).
// Audio onsets (for robot and human alike) come from each sample's audio span as the load
// stage aligned it, in the Align mode's audio window.
//
// Everything here is a pure function of the run folders and the corpus (no clock): the same
// inputs give the same table.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "curation/core/sequence.h"
#include "io/corpus.h"
#include "io/sequence_ref.h"
#include "retarget/metrics/align_bc.h"

namespace ikeer::retarget {
struct RobotDescription;
class KeypointMap;
}  // namespace ikeer::retarget

namespace ikeer::curation {

// One variant's finished run.
struct EvalVariantRun {
  std::string label;
  std::filesystem::path run_dir;                            // a merged, complete run folder
  std::string metrics_stage = "retarget_metrics";           // id of its retarget_metrics stage
  std::shared_ptr<const retarget::RobotDescription> robot;  // the job's robot
  // The keypoint map of its retarget_metrics stage: the links of the Align and diversity
  // columns (metrics.align), the set the stage itself uses.
  std::shared_ptr<const retarget::KeypointMap> map;
};

// Decodes one corpus sequence with audio and human keypoints (the `load` and `human_fk` stages).
using HumanLoader = std::function<Sequence(const io::SequenceRef& ref)>;

struct EvalTableInputs {
  std::vector<EvalVariantRun> variants;      // at least one
  std::string corpus_root;                   // the corpus the variants ran on
  std::shared_ptr<const io::Corpus> corpus;  // the same, opened (its sequences by id)
  HumanLoader load_human;
  retarget::BeatMode align_mode = retarget::BeatMode::kPaper;
};

// The nine columns' keys, in table order (fps is filled in by the caller: it is a property of
// the runs, not of the outputs).
const std::vector<std::string>& EvalMetricKeys();
// The feasibility table's keys, in table order.
const std::vector<std::string>& FeasibilityKeys();
// Key -> unit, e.g. "g_mpjpe" -> "m" (both tables' keys).
const std::vector<std::pair<std::string, std::string>>& EvalUnits();

struct EvalRow {
  std::string label;
  double g_mpjpe = 0, foot_contact_distance = 0, skating_velocity = 0, align = 0, ncc = 0, jerk = 0,
         joint_violation = 0, diversity = 0;
  double fps = 0;
  // The feasibility table: FeasibilityKeys() -> value (NaN when undefined).
  std::map<std::string, double> feasibility;
  std::string fps_source;                     // "run" or "stats" (see eval_runner.h)
  int64_t align_scored = 0;                   // samples with a defined BC
  int64_t align_skipped = 0;                  // samples of T <= 2M or without onsets
  int64_t kept = 0, dropped = 0, failed = 0;  // the whole run's counts
  // Value of one of EvalMetricKeys() (fps included) or FeasibilityKeys().
  double Get(const std::string& key) const;
};

struct EvalHuman {
  double align = 0, align_links = 0, ncc = 0, diversity = 0;
  int64_t align_scored = 0, align_skipped = 0;
};

struct EvalTable {
  retarget::BeatMode align_mode = retarget::BeatMode::kPaper;
  std::vector<EvalRow> rows;  // in the order of the inputs
  EvalHuman human;
  std::vector<std::string> ids;  // the scored sequences (ids), sorted
  int64_t samples = 0;           // their samples
  int64_t frames = 0;            // their frames (sum over samples)
  double fps = 0;                // motion frame rate of the scored samples (30 for BEAT2)
  int64_t not_kept_by_all = 0;   // rows kept by some variants only
  int64_t different_pieces = 0;  // rows kept by all, but cut into different samples
};

// Reads the runs and computes the table. Throws Error naming the file (and sequence) when a run
// folder is incomplete or inconsistent (a listing or sample member missing, wrong shapes).
EvalTable ComputeEvalTable(const EvalTableInputs& inputs);

}  // namespace ikeer::curation
