#include "curation/core/sequence.h"

#include <algorithm>
#include <cstdint>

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
    const io::SmplxMotion& m = *seq.motion;
    io::SmplxMotion& pm = out.motion.emplace();
    pm.fps = m.fps;
    pm.poses = m.poses.middleRows(b, n);
    if (CheckRows(m.trans.rows(), T, "motion.trans", seq)) pm.trans = m.trans.middleRows(b, n);
    pm.betas = m.betas;
    pm.model = m.model;
    pm.gender = m.gender;
    pm.source_skeleton = m.source_skeleton;
    pm.up_axis = m.up_axis;
  }
  if (seq.joints) {
    const io::JointMotion& m = *seq.joints;
    io::JointMotion& pm = out.joints.emplace();
    pm.fps = m.fps;
    pm.names = m.names;
    pm.parents = m.parents;
    pm.rest_p_WJ = m.rest_p_WJ;
    pm.num_frames = n;
    const size_t J = m.names.size();
    pm.p_WJ.assign(m.p_WJ.begin() + b * J, m.p_WJ.begin() + (b + n) * J);
    pm.R_WJ.assign(m.R_WJ.begin() + b * J, m.R_WJ.begin() + (b + n) * J);
  }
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
    const retarget::HumanKeypoints& h = *seq.human;
    CheckRows(h.num_frames(), T, "human keypoints", seq);
    retarget::HumanKeypoints& ph = out.human.emplace(h.fps(), n, h.skeleton(), h.joints());
    for (int t = 0; t < n; ++t) {
      for (int j : h.joints()) {
        ph.mutable_position(t, j) = h.position(b + t, j);
        ph.mutable_orientation(t, j) = h.orientation(b + t, j);
      }
    }
  }

  if (seq.retarget) {
    CheckRows(seq.retarget->targets.frames(), T, "retarget targets", seq);
    out.retarget = retarget::SliceRetargetInputs(*seq.retarget, b, b + n);
  }
  const retarget::RobotTrajectory& r = seq.robot;
  out.robot.fps = r.fps;
  if (CheckRows(r.q.rows(), T, "robot.q", seq)) out.robot.q = r.q.middleRows(b, n);
  if (CheckRows(r.p_WR.rows(), T, "robot.p_WR", seq)) out.robot.p_WR = r.p_WR.middleRows(b, n);
  if (CheckRows(static_cast<int64_t>(r.R_WR.size()), T, "robot.R_WR", seq)) {
    out.robot.R_WR.assign(r.R_WR.begin() + b, r.R_WR.begin() + b + n);
  }
  if (CheckRows(r.contacts.rows(), T, "robot.contacts", seq)) {
    out.robot.contacts = r.contacts.middleRows(b, n);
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
