// The per-sequence record every stage reads and writes: the only way stages exchange data.
//
// The engine creates one `Sequence` per corpus entry, hands it through the stage graph in order
// and, if every stage kept it, turns it into a sample. Stages never talk to each other and
// there is no global state: what `load` decoded, what `human_fk` computed, what `ik_init`
// solved, all lives here, together with every stage's decision and metrics (the report).
//
// Pieces: under the job's `trim` policy the engine may cut a record into pieces
// (SliceSequence) and run the remaining stages on each. A stage then sees a shorter Sequence
// whose frames start at 0 — every per-frame array, the audio and the keypoints are that piece's
// — and `frame_offset` says where the piece starts in the source motion (for a stage that
// wants source times: t_source = (frame_offset + t) / fps). Frame ranges a stage returns
// (StageResult::bad_frames) are in the frames it sees.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/audio.h"
#include "io/joint_motion.h"
#include "io/mel.h"
#include "io/sequence_ref.h"
#include "io/smplx_motion.h"
#include "retarget/human_fk.h"
#include "retarget/retarget_setup.h"
#include "retarget/robot_trajectory.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::curation {

enum class Decision { kKeep, kDrop, kFail };
const char* DecisionName(Decision d);  // "keep" / "drop" / "fail"

// Metric name -> value, sorted by name so reports are byte-stable. NaN is allowed and means
// "not defined for this sequence" (e.g. skating when the feet never touch); writers emit it
// as JSON null.
using Metrics = std::map<std::string, double>;

// A frame range [begin, end) of the source motion.
struct FrameRange {
  int begin = 0;
  int end = 0;
  int size() const { return end - begin; }
};

// One stage's verdict on one sequence, as recorded in the report.
struct StageOutcome {
  std::string stage;  // the stage's id in the job (its name unless the job renamed it)
  Decision decision = Decision::kKeep;
  std::string reason;   // machine-readable reason code for drop/fail, e.g. "floating"
  std::string details;  // human-readable explanation with the numbers
  Metrics metrics;
  double seconds = 0;  // wall time spent (reports only; never written into shards)
};

struct Sequence {
  io::SequenceRef ref;
  // Index in the source motion of this record's frame 0: 0 unless the engine trimmed the
  // sequence and this is one of its pieces.
  int frame_offset = 0;

  // --- filled by the `load` stage ---
  std::string source_hash;  // SHA-256 of the motion file's bytes
  // The source motion, at the job's rate (corpus.fps; else the file's): SMPL-X parameters
  // (BEAT2, AMASS) or global joint frames (BVH). Exactly one is set after `load`.
  std::optional<io::SmplxMotion> motion;
  std::optional<io::JointMotion> joints;
  std::string source_format;    // the corpus format ("beat2", "amass", "bvh")
  std::string source_skeleton;  // "smplx", "smplh", or the skeleton map's name ("cmu")
  double source_fps = 0;        // the file's own rate, before any resampling
  io::Audio audio;              // the audio span of the motion, 16 kHz mono (may be empty)
  bool has_audio = false;
  double audio_overlap_s = 0;    // seconds of motion that have audio under them
  double audio_source_s = 0;     // length of the audio file (s)
  io::FeatureMatrix log_mel;     // (T, 80) natural-log mel power at the motion frames
  Eigen::VectorXd audio_energy;  // (T) E_a, the method's audio energy envelope

  // --- filled by `human_fk` ---
  std::optional<retarget::HumanKeypoints> human;

  // --- filled by `retarget_targets` (from `human` and the job's retarget section) ---
  // Foot contacts, human -> robot scaling and the per-frame targets: made once per sequence
  // and read by every stage that retargets or measures against the targets.
  std::optional<retarget::RetargetInputs> retarget;

  // --- filled by the retargeting stages ---
  retarget::RobotTrajectory robot;
  // The FK of every frame of `robot`, made on first use by RobotFk() and shared by every stage
  // that measures or judges the trajectory (one FK pass however many read it). A cache: it is
  // recomputed when `robot` is no longer the trajectory it was made from.
  std::shared_ptr<const retarget::TrajectoryFk> robot_fk;

  // --- filled by any stage ---
  // Stages that trim (rather than drop) record the clean pieces here; empty = the whole motion.
  std::vector<FrameRange> keep_ranges;
  std::vector<StageOutcome> outcomes;

  // The FK of `robot` on `model` (robot_fk, computed now if it is missing or stale). Throws
  // Error when the trajectory's arrays do not fit the model.
  const retarget::TrajectoryFk& RobotFk(const retarget::RobotModel& model);

  int frames() const { return motion ? motion->frames() : joints ? joints->num_frames : 0; }
  double fps() const { return motion ? motion->fps : joints ? joints->fps : 30.0; }
  // Metrics of all stages, flattened as "<stage>.<metric>".
  Metrics AllMetrics() const;
};

// The frames [range.begin, range.end) of `seq` as a record of their own, frames starting at 0
// and frame_offset = seq.frame_offset + range.begin. Every per-frame member is sliced: the
// motion's poses and trans, log_mel rows, audio_energy, the human keypoints, the retarget inputs
// (contacts and targets sliced; the scaling and the whole sequence's ground kept, so a piece is
// judged against the targets its trajectory was solved for), the robot trajectory (p_WR, R_WR,
// q, contacts) and its FK cache (when current); keep_ranges are intersected with the range and
// shifted (a piece that none of them touches gets the single empty range {0, 0}: nothing to
// keep, since an empty list would mean the whole piece). The audio is cut at the source's
// frame-to-sample alignment, samples [round(f0·rate/fps), round(f1·rate/fps)) with f0, f1 the range
// in source frames, counted from the audio's own first sample — so a piece of a piece holds the
// same samples as the piece cut directly. audio_overlap_s becomes the piece's seconds under real
// audio. Per-sequence members (ref, source_hash, betas, model, gender, rates, has_audio,
// audio_source_s) and the outcomes are copied. Members that are empty stay empty. Throws Error for
// a range outside [0, frames()) or empty, or a per-frame member whose length is neither 0 nor
// frames().
Sequence SliceSequence(const Sequence& seq, const FrameRange& range);

}  // namespace ikeer::curation
