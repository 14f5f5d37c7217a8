// One sample's members (~510 lines; one concept): the npy arrays, the json and the report
// share the keys, the pieces and the trim cuts computed here.
#include "curation/sample_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/audio.h"
#include "io/audio_features.h"
#include "io/error.h"
#include "io/format_fixed.h"
#include "io/npy.h"
#include "io/npz.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string RelativeTo(const std::string& path, const std::string& root) {
  if (root.empty() || path.empty()) return path;
  std::filesystem::path rel = std::filesystem::path(path).lexically_relative(root);
  const std::string s = rel.string();
  return s.empty() || s.rfind("..", 0) == 0 ? path : s;
}

std::string Npy(std::vector<int64_t> shape, const std::vector<float>& values) {
  return io::SerializeNpy(io::NpyArray::FromFloats(std::move(shape), values));
}

struct Piece {
  int begin;
  int end;
};

ShardSample EncodePiece(const Sequence& seq, const EncodeContext& ctx, const Piece& piece,
                        const std::string& key, const json& meta) {
  const retarget::RobotTrajectory& r = seq.robot;
  const int T = piece.end - piece.begin;
  const int dofs = static_cast<int>(r.q.cols());
  std::vector<float> motion(static_cast<size_t>(T) * (6 + dofs + 3));
  std::vector<float> dof(static_cast<size_t>(T) * dofs);
  std::vector<float> root_pos(static_cast<size_t>(T) * 3);
  std::vector<float> root_quat(static_cast<size_t>(T) * 4);
  std::vector<bool> contacts(static_cast<size_t>(T) * 2, false);
  const int width = 6 + dofs + 3;
  for (int t = 0; t < T; ++t) {
    const int s = piece.begin + t;
    Eigen::Quaterniond q = r.R_WR[s].normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // canonical hemisphere: deterministic sign
    const Eigen::Matrix3d R_WR = q.toRotationMatrix();
    float* row = &motion[static_cast<size_t>(t) * width];
    for (int c = 0; c < 2; ++c) {
      for (int i = 0; i < 3; ++i) row[3 * c + i] = static_cast<float>(R_WR(i, c));
    }
    for (int j = 0; j < dofs; ++j) {
      row[6 + j] = static_cast<float>(r.q(s, j));
      dof[static_cast<size_t>(t) * dofs + j] = static_cast<float>(r.q(s, j));
    }
    for (int i = 0; i < 3; ++i) {
      row[6 + dofs + i] = static_cast<float>(r.p_WR(s, i));
      root_pos[static_cast<size_t>(t) * 3 + i] = static_cast<float>(r.p_WR(s, i));
    }
    root_quat[static_cast<size_t>(t) * 4 + 0] = static_cast<float>(q.x());
    root_quat[static_cast<size_t>(t) * 4 + 1] = static_cast<float>(q.y());
    root_quat[static_cast<size_t>(t) * 4 + 2] = static_cast<float>(q.z());
    root_quat[static_cast<size_t>(t) * 4 + 3] = static_cast<float>(q.w());
    if (r.contacts.rows() == r.frames() && r.contacts.cols() == 2) {
      contacts[static_cast<size_t>(t) * 2 + 0] = r.contacts(s, 0) > 0.5;
      contacts[static_cast<size_t>(t) * 2 + 1] = r.contacts(s, 1) > 0.5;
    }
  }
  const int mel_bins = static_cast<int>(seq.log_mel.cols());
  std::vector<float> mel(static_cast<size_t>(T) * mel_bins, 0.0f);
  if (seq.log_mel.rows() >= piece.end) {
    for (int t = 0; t < T; ++t) {
      for (int b = 0; b < mel_bins; ++b) {
        mel[static_cast<size_t>(t) * mel_bins + b] = seq.log_mel(piece.begin + t, b);
      }
    }
  }

  ShardSample sample;
  sample.key = key;
  sample.members.emplace_back("motion.npy", Npy({T, width}, motion));
  sample.members.emplace_back("dof.npy", Npy({T, dofs}, dof));
  sample.members.emplace_back("root_pos.npy", Npy({T, 3}, root_pos));
  sample.members.emplace_back("root_quat.npy", Npy({T, 4}, root_quat));
  sample.members.emplace_back("contacts.npy",
                              io::SerializeNpy(io::NpyArray::FromBools({T, 2}, contacts)));
  sample.members.emplace_back("mel.npy", Npy({T, mel_bins}, mel));
  if (ctx.write_audio && seq.audio.sample_rate > 0) {
    // Source frame f starts at sample round(f * rate / fps), exactly as the load stage aligned
    // it; the record's audio starts at its frame 0, i.e. at source frame frame_offset.
    const int rate = seq.audio.sample_rate;
    const int64_t origin = io::FrameCenterSample(seq.frame_offset, rate, seq.fps());
    const int64_t a0 =
        io::FrameCenterSample(seq.frame_offset + piece.begin, rate, seq.fps()) - origin;
    const int64_t a1 = std::min<int64_t>(
        io::FrameCenterSample(seq.frame_offset + piece.end, rate, seq.fps()) - origin,
        static_cast<int64_t>(seq.audio.samples.size()));
    io::Audio span;
    span.sample_rate = seq.audio.sample_rate;
    if (a1 > a0)
      span.samples.assign(seq.audio.samples.begin() + a0, seq.audio.samples.begin() + a1);
    sample.members.emplace_back("audio.wav", io::EncodeWavFloat(span));
  }
  sample.members.emplace_back("json", meta.dump(1) + "\n");
  (void)ctx;
  return sample;
}

}  // namespace

const StageOutcome* FirstRejection(const Sequence& seq) {
  for (const StageOutcome& o : seq.outcomes) {
    if (o.decision != Decision::kKeep) return &o;
  }
  return nullptr;
}

json MetricsJson(const Sequence& seq) {
  json metrics = json::object();
  for (const StageOutcome& o : seq.outcomes) {
    json m = json::object();
    for (const auto& [name, value] : o.metrics) m[name] = NumberOrNull(value);
    metrics[o.stage] = m;
  }
  return metrics;
}

std::string SampleKeyForPiece(const std::string& id, int piece, int pieces) {
  if (pieces <= 1) return id;
  char buf[16];
  std::snprintf(buf, sizeof(buf), "_part%02d", piece);
  return id + buf;
}

bool ProcessedSequence::trimmed() const {
  for (const TrimCut& c : cuts) {
    if (!c.pieces.empty()) return true;
  }
  return false;
}

namespace {

json MetricsObject(const Metrics& metrics) {
  json m = json::object();
  for (const auto& [name, value] : metrics) m[name] = NumberOrNull(value);
  return m;
}

// The report's `stages` entries of outcomes[from, end).
json StagesJson(const std::vector<StageOutcome>& outcomes, size_t from) {
  json stages = json::array();
  for (size_t i = from; i < outcomes.size(); ++i) {
    const StageOutcome& o = outcomes[i];
    json s = {{"stage", o.stage}, {"decision", DecisionName(o.decision)}};
    if (!o.reason.empty()) s["reason"] = o.reason;
    if (!o.details.empty()) s["details"] = o.details;
    s["metrics"] = MetricsObject(o.metrics);
    s["seconds"] = o.seconds;
    stages.push_back(s);
  }
  return stages;
}

json SourceJson(const Sequence& seq, const EncodeContext& ctx) {
  return {{"motion", RelativeTo(seq.ref.motion_path, ctx.corpus_root)},
          {"audio", RelativeTo(seq.ref.audio_path, ctx.corpus_root)},
          {"motion_sha256", seq.source_hash},
          {"format", seq.source_format},
          {"skeleton", seq.source_skeleton},
          {"fps", seq.source_fps}};
}

json ReportHeader(const Sequence& seq, const EncodeContext& ctx, int frames, Decision decision) {
  return {{"id", seq.ref.id},
          {"split", seq.ref.split},
          {"speaker", seq.ref.Tag("speaker")},
          {"speaker_id", seq.ref.TagInt("speaker_id")},
          {"emotion", seq.ref.Tag("emotion")},
          {"source", SourceJson(seq, ctx)},
          {"frames", frames},
          {"fps", seq.fps()},
          {"decision", DecisionName(decision)},
          {"config_hash", ctx.config_hash}};
}

json RejectedRow(const Sequence& seq, const StageOutcome& rejection, int frames) {
  return {{"id", seq.ref.id},
          {"split", seq.ref.split},
          {"decision", DecisionName(rejection.decision)},
          {"stage", rejection.stage},
          {"reason", rejection.reason},
          {"details", rejection.details},
          {"frames", frames},
          {"metrics", MetricsJson(seq)}};
}

bool HasRobot(const Sequence& seq) {
  return !seq.robot.empty() && seq.robot.frames() == seq.frames();
}

// The parts of a kept record that become samples: its keep_ranges, or the whole record.
std::vector<Piece> KeptPieces(const Sequence& seq) {
  std::vector<Piece> pieces;
  if (seq.keep_ranges.empty()) {
    pieces.push_back({0, seq.frames()});
  } else {
    for (const FrameRange& r : seq.keep_ranges) {
      if (r.size() > 0) pieces.push_back({r.begin, r.end});
    }
  }
  return pieces;
}

// Encodes one sample of a kept record (when it has a robot trajectory) into `out` and returns
// its manifest entry. `trim` (null unless the record is a piece of a trimmed sequence) goes
// into the metadata.
json EncodeKeptPiece(const Sequence& seq, const EncodeContext& ctx, const Piece& p,
                     const std::string& key, const json& metrics, const json& trim,
                     EncodedSequence* out) {
  const int begin = seq.frame_offset + p.begin;  // in the source
  const int frames = p.end - p.begin;
  json meta = {{"key", key},
               {"id", seq.ref.id},
               {"fps", seq.fps()},
               {"frames", frames},
               {"duration_s", frames / seq.fps()},
               {"frame_offset", begin},
               {"time_offset_s", begin / seq.fps()},
               {"sample_rate", seq.audio.sample_rate},
               {"has_audio", seq.has_audio},
               {"split", seq.ref.split},
               {"speaker", seq.ref.Tag("speaker")},
               {"speaker_id", seq.ref.TagInt("speaker_id")},
               {"emotion", seq.ref.Tag("emotion")},
               {"source", SourceJson(seq, ctx)},
               {"robot", {{"name", ctx.robot_name}, {"hash", ctx.robot_hash}}},
               {"config_hash", ctx.config_hash},
               {"joint_names", ctx.joint_names},
               {"motion_layout", "rot6d[R(:,0) R(:,1)] (6) | dof (29) | root_pos (3)"},
               {"root_quat_order", "xyzw"},
               {"frame", "Z-up, X forward, Y left; metres, radians"},
               {"metrics", metrics}};
  if (!trim.is_null()) meta["trim"] = trim;
  json sample_row = {{"key", key},
                     {"frames", frames},
                     {"frame_offset", begin},
                     {"duration_s", frames / seq.fps()}};
  if (HasRobot(seq)) {
    out->samples.push_back(EncodePiece(seq, ctx, p, key, meta));
    if (ctx.exports.any() && ctx.robot != nullptr) {
      sample_row["exports"] = EncodeSampleExports(seq.robot, p.begin, p.end, key, ctx.exports,
                                                  *ctx.robot, &out->side_files);
    }
  }
  return sample_row;
}

json RangeJson(const FrameRange& r) { return json::array({r.begin, r.end}); }
json RangesJson(const std::vector<FrameRange>& ranges) {
  json out = json::array();
  for (const FrameRange& r : ranges) out.push_back(RangeJson(r));
  return out;
}
json SecondsJson(const std::vector<FrameRange>& ranges, double fps) {
  json out = json::array();
  for (const FrameRange& r : ranges) out.push_back(json::array({r.begin / fps, r.end / fps}));
  return out;
}

// The frames of `span` outside `pieces` (sorted, disjoint, inside span).
std::vector<FrameRange> RemovedFrames(const TrimCut& cut) {
  std::vector<FrameRange> out;
  int cursor = cut.span.begin;
  for (const FrameRange& p : cut.pieces) {
    if (p.begin > cursor) out.push_back({cursor, p.begin});
    cursor = std::max(cursor, p.end);
  }
  if (cut.span.end > cursor) out.push_back({cursor, cut.span.end});
  return out;
}

int FramesCut(const TrimCut& cut) {
  if (cut.pieces.empty()) return 0;  // an attempt: the piece was dropped, not cut
  int n = 0;
  for (const FrameRange& r : RemovedFrames(cut)) n += r.size();
  return n;
}

json CutsJson(const std::vector<TrimCut>& cuts, double fps) {
  json out = json::array();
  for (const TrimCut& c : cuts) {
    json j = {{"stage", c.stage},
              {"reason", c.reason},
              {"details", c.details},
              {"metrics", MetricsObject(c.metrics)},
              {"seconds", c.seconds},
              {"depth", c.depth},
              {"span_frames", RangeJson(c.span)},
              {"span_s", json::array({c.span.begin / fps, c.span.end / fps})},
              {"bad_frames", RangesJson(c.bad)},
              {"bad_s", SecondsJson(c.bad, fps)},
              {"removed_frames",
               RangesJson(c.pieces.empty() ? std::vector<FrameRange>{} : RemovedFrames(c))},
              {"pieces_frames", RangesJson(c.pieces)},
              {"frames_cut", FramesCut(c)}};
    if (!c.note.empty()) j["note"] = c.note;
    out.push_back(j);
  }
  return out;
}

std::string PartKey(const std::string& id, size_t piece) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "_part%02zu", piece);
  return id + buf;
}

}  // namespace

EncodedSequence EncodeSequence(const Sequence& seq, const EncodeContext& ctx) {
  EncodedSequence out;
  const StageOutcome* rejection = FirstRejection(seq);
  out.decision = rejection ? rejection->decision : Decision::kKeep;
  out.report = ReportHeader(seq, ctx, seq.frames(), out.decision);
  out.report["stages"] = StagesJson(seq.outcomes, 0);
  if (rejection != nullptr) {
    out.report["reason"] = rejection->reason;
    out.row = RejectedRow(seq, *rejection, seq.frames());
    return out;
  }

  // Kept: one sample per clean piece (the whole motion unless a stage trimmed it).
  const std::vector<Piece> pieces = KeptPieces(seq);
  const json metrics = MetricsJson(seq);
  json samples = json::array();
  for (size_t k = 0; k < pieces.size(); ++k) {
    const std::string key =
        SampleKeyForPiece(seq.ref.id, static_cast<int>(k), static_cast<int>(pieces.size()));
    samples.push_back(EncodeKeptPiece(seq, ctx, pieces[k], key, metrics, json(), &out));
  }
  out.row = {{"id", seq.ref.id},
             {"split", seq.ref.split},
             {"speaker", seq.ref.Tag("speaker")},
             {"frames", seq.frames()},
             {"duration_s", seq.frames() / seq.fps()},
             {"samples", samples},
             {"metrics", metrics}};
  if (!HasRobot(seq)) out.row["note"] = "no robot trajectory (the job has no retargeting stage)";
  out.report["samples"] = samples;
  return out;
}

EncodedSequence EncodeProcessed(const ProcessedSequence& processed, const EncodeContext& ctx) {
  if (processed.pieces.empty()) throw Error("EncodeProcessed: no record to encode");
  const Sequence& first = processed.pieces.front();
  const double fps = first.fps();
  if (!processed.trimmed()) {
    EncodedSequence out = EncodeSequence(first, ctx);
    if (!processed.cuts.empty()) out.report["trim"] = {{"cuts", CutsJson(processed.cuts, fps)}};
    return out;
  }

  EncodedSequence out;
  const std::string& id = first.ref.id;
  const int T = processed.source_frames;
  int64_t kept = 0, dropped = 0, failed = 0, frames_kept = 0;
  const Sequence* first_failed = nullptr;
  const Sequence* first_dropped = nullptr;
  json piece_reports = json::array(), piece_rows = json::array(), all_samples = json::array();
  json rejected_pieces = json::array();
  for (size_t i = 0; i < processed.pieces.size(); ++i) {
    const Sequence& piece = processed.pieces[i];
    const std::string base = PartKey(id, i);
    json report = {{"piece", i},
                   {"key", base},
                   {"frame_offset", piece.frame_offset},
                   {"frames", piece.frames()},
                   {"time_offset_s", piece.frame_offset / fps},
                   {"duration_s", piece.frames() / fps},
                   {"stages", StagesJson(piece.outcomes, processed.shared_outcomes)}};
    if (const StageOutcome* rejection = FirstRejection(piece)) {
      const bool fail = rejection->decision == Decision::kFail;
      ++(fail ? failed : dropped);
      if (fail && first_failed == nullptr) first_failed = &piece;
      if (!fail && first_dropped == nullptr) first_dropped = &piece;
      report["decision"] = DecisionName(rejection->decision);
      report["stage"] = rejection->stage;
      report["reason"] = rejection->reason;
      report["details"] = rejection->details;
      rejected_pieces.push_back({{"piece", i},
                                 {"key", base},
                                 {"decision", DecisionName(rejection->decision)},
                                 {"stage", rejection->stage},
                                 {"reason", rejection->reason}});
    } else {
      ++kept;
      frames_kept += piece.frames();
      const json metrics = MetricsJson(piece);
      const json trim = {{"piece", i}, {"source_frames", T}, {"source_duration_s", T / fps}};
      const std::vector<Piece> parts = KeptPieces(piece);
      json samples = json::array();
      for (size_t k = 0; k < parts.size(); ++k) {
        const std::string key =
            SampleKeyForPiece(base, static_cast<int>(k), static_cast<int>(parts.size()));
        samples.push_back(EncodeKeptPiece(piece, ctx, parts[k], key, metrics, trim, &out));
        all_samples.push_back(samples.back());
      }
      report["decision"] = DecisionName(Decision::kKeep);
      report["samples"] = samples;
      json row = {{"id", id},
                  {"key", base},
                  {"split", piece.ref.split},
                  {"speaker", piece.ref.Tag("speaker")},
                  {"frames", piece.frames()},
                  {"duration_s", piece.frames() / fps},
                  {"frame_offset", piece.frame_offset},
                  {"time_offset_s", piece.frame_offset / fps},
                  {"samples", samples},
                  {"metrics", metrics},
                  {"trim", trim}};
      if (!HasRobot(piece)) row["note"] = "no robot trajectory (the job has no retargeting stage)";
      piece_rows.push_back(row);
    }
    piece_reports.push_back(report);
  }

  int64_t frames_cut = 0;
  json cut_summary = json::array();
  for (const TrimCut& c : processed.cuts) {
    if (c.pieces.empty()) continue;
    frames_cut += FramesCut(c);
    cut_summary.push_back({{"stage", c.stage},
                           {"reason", c.reason},
                           {"depth", c.depth},
                           {"frames_cut", FramesCut(c)},
                           {"pieces", c.pieces.size()}});
  }
  const json summary = {{"source_frames", T},
                        {"fps", fps},
                        {"frames_kept", frames_kept},
                        {"frames_cut", frames_cut},
                        {"seconds_cut", frames_cut / fps},
                        {"pieces",
                         {{"total", processed.pieces.size()},
                          {"kept", kept},
                          {"dropped", dropped},
                          {"failed", failed}}},
                        {"cuts", cut_summary},
                        {"rejected_pieces", rejected_pieces}};

  const TrimCut& cut = processed.cuts.front();  // the whole sequence's (the first cut made)
  json stages = StagesJson(first.outcomes, 0);
  stages.erase(stages.begin() + static_cast<std::ptrdiff_t>(processed.shared_outcomes),
               stages.end());
  stages.push_back({{"stage", cut.stage},
                    {"decision", "trim"},
                    {"reason", cut.reason},
                    {"details", cut.details},
                    {"metrics", MetricsObject(cut.metrics)},
                    {"seconds", cut.seconds}});

  if (kept > 0) {
    out.decision = Decision::kKeep;
    out.row = {{"id", id},       {"split", first.ref.split}, {"speaker", first.ref.Tag("speaker")},
               {"frames", T},    {"duration_s", T / fps},    {"pieces", piece_rows},
               {"trim", summary}};
  } else {
    const Sequence& blamed = first_failed != nullptr ? *first_failed : *first_dropped;
    const StageOutcome& rejection = *FirstRejection(blamed);
    out.decision = rejection.decision;
    out.row = RejectedRow(blamed, rejection, T);
    out.row["details"] = "trimmed by " + cut.stage + "/" + cut.reason + " into " +
                         std::to_string(processed.pieces.size()) + " piece(s), none kept; " +
                         PartKey(id, static_cast<size_t>(&blamed - processed.pieces.data())) +
                         ": " + rejection.details;
    out.row["trim"] = summary;
  }
  out.report = ReportHeader(first, ctx, T, out.decision);
  out.report["stages"] = stages;
  json trim_report = summary;
  trim_report["cuts"] = CutsJson(processed.cuts, fps);
  out.report["trim"] = trim_report;
  out.report["pieces"] = piece_reports;
  if (kept > 0) {
    out.report["samples"] = all_samples;
  } else {
    out.report["reason"] = out.row["reason"];
  }
  out.trim_note = "trim " + id + " stage=" + cut.stage + " reason=" + cut.reason + " kept " +
                  std::to_string(kept) + "/" + std::to_string(processed.pieces.size()) +
                  " pieces, cut " + io::FormatFixed(frames_cut / fps, 2) + " of " +
                  io::FormatFixed(T / fps, 2) + " s";
  return out;
}

}  // namespace ikeer::curation
