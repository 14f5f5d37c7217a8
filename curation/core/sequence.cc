#include "curation/core/sequence.h"

#include <algorithm>
#include <cstdint>
#include <memory>

#include "io/audio_features.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

// Per-frame members are either absent (0 rows) or one row per frame; anything else is a bug in
// the stage that filled them, and slicing it would hide that.
bool CheckRows(int64_t rows, int frames, const std::string& member, const Sequence& seq) {
  if (rows == 0) return false;
  if (rows != frames) {
    throw Error("SliceSequence(" + seq.ref.id + "): " + member + " has " + std::to_string(rows) +
                " rows, the motion " + std::to_string(frames) + " frames");
  }
  return true;
}

}  // namespace

const retarget::TrajectoryFk& Sequence::RobotFk(const retarget::RobotModel& model) {
  if (!robot_fk || !robot_fk->Matches(model, robot)) {
    robot_fk = std::make_shared<const retarget::TrajectoryFk>(model, robot);
  }
  return *robot_fk;
}

Metrics Sequence::AllMetrics() const {
  Metrics all;
  for (const StageOutcome& o : outcomes) {
    for (const auto& [name, value] : o.metrics) all[o.stage + "." + name] = value;
  }
  return all;
}

Sequence SliceSequence(const Sequence& seq, const FrameRange& range) {
  const int T = seq.frames();
  if (range.begin < 0 || range.end > T || range.begin >= range.end) {
    throw Error("SliceSequence(" + seq.ref.id + "): frames [" + std::to_string(range.begin) + ", " +
                std::to_string(range.end) + ") are not a non-empty part of [0, " +
                std::to_string(T) + ")");
  }
  const int b = range.begin;
  const int n = range.size();
  Sequence out;
  out.ref = seq.ref;
  out.frame_offset = seq.frame_offset + b;
  out.source_hash = seq.source_hash;
  out.source_format = seq.source_format;
  out.source_skeleton = seq.source_skeleton;
  out.source_fps = seq.source_fps;
  out.outcomes = seq.outcomes;

  if (seq.motion) {
    CheckRows(seq.motion->trans.rows(), T, "motion.trans", seq);
    out.motion = seq.motion->Slice(b, range.end);
  }
  if (seq.joints) out.joints = seq.joints->Slice(b, range.end);
  const double fps = seq.fps();

  // Audio: sample 0 of seq.audio is at source frame seq.frame_offset.
  out.has_audio = seq.has_audio;
  out.audio_source_s = seq.audio_source_s;
  out.audio.sample_rate = seq.audio.sample_rate;
  if (!seq.audio.samples.empty() && seq.audio.sample_rate > 0) {
    const int rate = seq.audio.sample_rate;
    const int64_t origin = io::FrameCenterSample(seq.frame_offset, rate, fps);
    const int64_t size = static_cast<int64_t>(seq.audio.samples.size());
    const int64_t a0 =
        std::clamp<int64_t>(io::FrameCenterSample(out.frame_offset, rate, fps) - origin, 0, size);
    const int64_t a1 = std::clamp<int64_t>(
        io::FrameCenterSample(out.frame_offset + n, rate, fps) - origin, a0, size);
    out.audio.samples.assign(seq.audio.samples.begin() + a0, seq.audio.samples.begin() + a1);
  }
  // Real audio covers source times [0, audio_source_s).
  if (seq.has_audio) {
    const double t0 = out.frame_offset / fps;
    const double t1 = (out.frame_offset + n) / fps;
    out.audio_overlap_s = std::max(0.0, std::min(t1, seq.audio_source_s) - t0);
  }
  if (CheckRows(seq.log_mel.rows(), T, "log_mel", seq)) {
    out.log_mel = seq.log_mel.middleRows(b, n);
  } else {
    out.log_mel.resize(0, seq.log_mel.cols());
  }
  if (CheckRows(seq.audio_energy.size(), T, "audio_energy", seq)) {
    out.audio_energy = seq.audio_energy.segment(b, n);
  }

  if (seq.human) {
    CheckRows(seq.human->num_frames(), T, "human keypoints", seq);
    out.human = seq.human->Slice(b, range.end);
  }
  if (seq.retarget) {
    CheckRows(seq.retarget->targets.frames(), T, "retarget targets", seq);
    out.retarget = retarget::SliceRetargetInputs(*seq.retarget, b, b + n);
  }
  const retarget::RobotTrajectory& r = seq.robot;
  CheckRows(r.q.rows(), T, "robot.q", seq);
  CheckRows(r.p_WR.rows(), T, "robot.p_WR", seq);
  CheckRows(static_cast<int64_t>(r.R_WR.size()), T, "robot.R_WR", seq);
  CheckRows(r.contacts.rows(), T, "robot.contacts", seq);
  out.robot = r.Slice(b, range.end);
  // The trajectory's FK cache, when it is the FK of this trajectory (a stale one is dropped).
  if (seq.robot_fk && seq.robot_fk->frames() == T &&
      seq.robot_fk->Matches(seq.robot_fk->model(), r)) {
    out.robot_fk = std::make_shared<const retarget::TrajectoryFk>(seq.robot_fk->Slice(b, b + n));
  }

  // keep_ranges: an empty list means "the whole record", so a piece that none of them touches
  // keeps an explicit empty range (nothing) rather than silently becoming whole.
  if (!seq.keep_ranges.empty()) {
    for (const FrameRange& k : seq.keep_ranges) {
      const int kb = std::max(k.begin, b) - b;
      const int ke = std::min(k.end, range.end) - b;
      if (ke > kb) out.keep_ranges.push_back({kb, ke});
    }
    if (out.keep_ranges.empty()) out.keep_ranges.push_back({0, 0});
  }
  return out;
}

}  // namespace ikeer::curation
