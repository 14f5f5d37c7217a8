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
// Everything written is a pure function of the inputs and the config: no wall-clock times, no
// thread ids, no absolute paths of the output folder.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "curation/core/sequence.h"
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
  // GMR-compatible export (`output.gmr_export`): needs the robot for body positions.
  const retarget::RobotDescription* robot = nullptr;
  bool gmr_export = false;
};

// Final decision of a sequence: the first drop/fail outcome, else keep.
const StageOutcome* FirstRejection(const Sequence& seq);

struct EncodedSequence {
  Decision decision = Decision::kKeep;
  std::vector<ShardSample> samples;  // kept sequences with a robot trajectory; one per piece
  nlohmann::json report;             // reports/<id>.json
  nlohmann::json row;                // manifest row (kept) or rejected row
  // Extra files of kept samples, relative to the output folder (e.g. the GMR export
  // "gmr/<key>.npz"), written atomically at commit.
  std::vector<std::pair<std::string, std::string>> side_files;
};

// The GMR layout many tracking-policy trainers read (YanjieZe/GMR's pickle, as .npz):
//   fps () float64; root_pos (T,3) float64 (m, W); root_rot (T,4) float64 (x, y, z, w);
//   dof_pos (T,29) float64 (rad, SDK order); dof_names (29,) <U; link_body_list (B,) <U (the
//   robot's moving bodies in model order, root first); local_body_pos (T,B,3) float64: each
//   body's origin in the root frame, p_RB = R_WRᵀ (p_WB − p_WR).
std::string EncodeGmrNpz(const retarget::RobotTrajectory& robot, int begin, int end,
                         const retarget::RobotDescription& description);

EncodedSequence EncodeSequence(const Sequence& seq, const EncodeContext& ctx);

// The `metrics` object of reports and rows: {stage: {metric: value}} (NaN -> null).
nlohmann::json MetricsJson(const Sequence& seq);

// Reads back a sample's arrays from its members (used by tests and `ikeer merge` checks).
std::string SampleKeyForPiece(const std::string& id, int piece, int pieces);

}  // namespace ikeer::curation
