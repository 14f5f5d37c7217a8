// Turns a finished sequence record into what the run writes: the WebDataset sample(s) of a kept
// sequence, its report, and its manifest or rejected row.
//
// Sample members (key = sequence id; every per-frame array has T rows at the motion's fps):
//   <key>.motion.npy     (T, 38) float32  [r6 (6) | q (29, SDK order) | p_WR (3)]; r6 = the first
//                                         two *columns* of R_WR, i.e. R[0,0] R[1,0] R[2,0]
//                                         R[0,1] R[1,1] R[2,1] (Zhou et al. 2019)
//   <key>.dof.npy        (T, 29) float32  joint angles (rad), SDK order
//   <key>.root_pos.npy   (T, 3)  float32  pelvis position in W (m; Z-up, X forward, Y left)
//   <key>.root_quat.npy  (T, 4)  float32  pelvis orientation in W, (x, y, z, w), w >= 0
//   <key>.contacts.npy   (T, 2)  bool     feet in contact (left, right)
//   <key>.mel.npy        (T, 80) float32  natural-log mel power at the frame times
//   <key>.audio.wav      float32 mono 16 kHz WAV of the motion's time span (optional)
//   <key>.json           metadata: rates, source and hashes, robot, joint names, metrics
//
// A sequence the `trim` policy cut (see ProcessedSequence) gives one sample per kept piece,
// keyed `<id>_partNN` with NN the piece's index in time order among all its pieces (a piece
// dropped later leaves a gap, so a key names the same frames whatever later stages decide);
// frame_offset / time_offset_s in the metadata are in the source motion, and its `trim` member
// says which piece of how long a source it is.
// Everything written is a pure function of the inputs and the config: no wall-clock times, no
// thread ids, no absolute paths of the output folder.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "curation/core/sequence.h"
#include "curation/exports/sample_exports.h"
#include "curation/shard_writer.h"

namespace ikeer::retarget {
struct RobotDescription;
}

namespace ikeer::curation {

struct EncodeContext {
  std::string config_hash;
  std::string robot_name;
  std::string robot_hash;
  std::vector<std::string> joint_names;  // robot joints in q order
  std::string corpus_root;               // source paths are written relative to it
  bool write_audio = true;
  // The robot, for the exports' kinematics; and which exports to write (`output.exports`, see
  // curation/exports/sample_exports.h).
  const retarget::RobotDescription* robot = nullptr;
  ExportSettings exports;
};

// Final decision of a sequence: the first drop/fail outcome, else keep.
const StageOutcome* FirstRejection(const Sequence& seq);

// One cut of the trim policy: a stage dropped a (piece of a) sequence and blamed some of its
// frames (StageResult::bad_frames); the engine widened them by the margin and kept the clean
// pieces that are long enough. All ranges are in source frames. A cut with no pieces records
// an attempt that kept nothing (`note` says why); the (piece of the) sequence was dropped.
struct TrimCut {
  std::string stage;  // stage id
  std::string reason;
  std::string details;
  Metrics metrics;
  int depth = 0;                   // 0 = the whole sequence, 1 = a piece of it, ...
  FrameRange span;                 // the frames that were cut
  std::vector<FrameRange> bad;     // what the stage blamed, clipped to span, sorted, merged
  std::vector<FrameRange> pieces;  // the clean pieces kept, in time order
  std::string note;                // for an attempt that kept nothing
  double seconds = 0;              // wall time of the stage run that asked for the cut
};

// What the engine made of one corpus sequence: the record itself (no cut), or its final pieces.
struct ProcessedSequence {
  // The final records in time order: one (the whole sequence) unless a cut was made; pieces
  // carry their frame_offset in the source.
  std::vector<Sequence> pieces;
  std::vector<TrimCut> cuts;  // in the order they were made (attempts that kept nothing too)
  int source_frames = 0;      // frames of the whole sequence
  // How many leading outcomes every piece shares: the stages run on the whole sequence before
  // the first cut.
  size_t shared_outcomes = 0;

  // True when a cut kept pieces, i.e. the outputs are the pieces rather than the whole record.
  bool trimmed() const;
};

struct EncodedSequence {
  Decision decision = Decision::kKeep;
  std::vector<ShardSample> samples;  // kept sequences with a robot trajectory; one per piece
  nlohmann::json report;             // reports/<id>.json
  nlohmann::json row;                // manifest row (kept) or rejected row
  // Extra files of kept samples, relative to the output folder (the exports, e.g.
  // "exports/csv/<key>.csv"), written atomically at commit.
  std::vector<std::pair<std::string, std::string>> side_files;
  // One line for the run log when the sequence was trimmed (empty otherwise).
  std::string trim_note;
};

EncodedSequence EncodeSequence(const Sequence& seq, const EncodeContext& ctx);

// Encodes what the engine made of a sequence. Not trimmed: EncodeSequence of its one record
// (plus, in the report, the attempts that kept nothing). Trimmed: kept when a piece was kept,
// with one sample per kept piece; the report lists the cuts (bad ranges in frames and seconds)
// and every piece with its range and outcome; the ledger row holds one manifest row per kept
// piece (`pieces`) and a `trim` summary. With no piece kept, a rejected row for the whole
// sequence: fail if a piece failed, else drop, with the stage and reason of the first such
// piece.
EncodedSequence EncodeProcessed(const ProcessedSequence& processed, const EncodeContext& ctx);

// The `metrics` object of reports and rows: {stage: {metric: value}} (NaN -> null).
nlohmann::json MetricsJson(const Sequence& seq);

// The key of piece `piece` of `pieces`: the id alone when there is one piece, else
// `<id>_partNN`.
std::string SampleKeyForPiece(const std::string& id, int piece, int pieces);

}  // namespace ikeer::curation
