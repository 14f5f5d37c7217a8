#include "curation/sample_encoder.h"

#include <cmath>
#include <filesystem>

#include "io/audio.h"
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
    // Frame i starts at sample round(i * rate / fps), exactly as the load stage aligned it.
    const double rate = seq.audio.sample_rate;
    const int64_t a0 = std::llround(piece.begin * rate / seq.fps());
    const int64_t a1 = std::min<int64_t>(std::llround(piece.end * rate / seq.fps()),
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

std::string EncodeGmrNpz(const retarget::RobotTrajectory& r, int begin, int end,
                         const retarget::RobotDescription& description) {
  const retarget::RobotModel& model = description.model;
  const int T = end - begin;
  const int B = model.num_bodies();
  const int nq = static_cast<int>(r.q.cols());
  std::vector<double> root_pos, root_rot, dof_pos, local_body_pos;
  root_pos.reserve(3 * T);
  root_rot.reserve(4 * T);
  dof_pos.reserve(static_cast<size_t>(nq) * T);
  local_body_pos.reserve(static_cast<size_t>(3) * B * T);
  retarget::RobotData<double> data(model);
  for (int s = begin; s < end; ++s) {
    Eigen::Quaterniond q = r.R_WR[s].normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::Matrix3d R_WR = q.toRotationMatrix();
    const Eigen::Vector3d p_WR = r.p_WR.row(s).transpose();
    const Eigen::VectorXd qs = r.q.row(s).transpose();
    retarget::ForwardKinematics(model, p_WR, R_WR, qs, &data);
    for (int i = 0; i < 3; ++i) root_pos.push_back(p_WR(i));
    for (double c : {q.x(), q.y(), q.z(), q.w()}) root_rot.push_back(c);
    for (int j = 0; j < nq; ++j) dof_pos.push_back(qs(j));
    for (int b = 0; b < B; ++b) {
      const Eigen::Vector3d p_RB = R_WR.transpose() * (data.X_WB[b].p - p_WR);
      for (int i = 0; i < 3; ++i) local_body_pos.push_back(p_RB(i));
    }
  }
  std::vector<std::string> bodies;
  for (const auto& body : model.bodies()) bodies.push_back(body.link);
  std::vector<std::pair<std::string, io::NpyArray>> arrays;
  arrays.emplace_back("fps", io::NpyArray::ScalarFloat64(r.fps));
  arrays.emplace_back("root_pos", io::NpyArray::FromDoubles({T, 3}, root_pos));
  arrays.emplace_back("root_rot", io::NpyArray::FromDoubles({T, 4}, root_rot));
  arrays.emplace_back("dof_pos", io::NpyArray::FromDoubles({T, nq}, dof_pos));
  arrays.emplace_back(
      "dof_names", io::NpyArray::FromStrings({static_cast<int64_t>(description.joint_names.size())},
                                             description.joint_names));
  arrays.emplace_back("link_body_list",
                      io::NpyArray::FromStrings({static_cast<int64_t>(bodies.size())}, bodies));
  arrays.emplace_back("local_body_pos", io::NpyArray::FromDoubles({T, B, 3}, local_body_pos));
  return io::SerializeNpz(arrays, io::NpzCompression::kStored);
}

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

EncodedSequence EncodeSequence(const Sequence& seq, const EncodeContext& ctx) {
  EncodedSequence out;
  const StageOutcome* rejection = FirstRejection(seq);
  out.decision = rejection ? rejection->decision : Decision::kKeep;

  json stages = json::array();
  for (const StageOutcome& o : seq.outcomes) {
    json s = {{"stage", o.stage}, {"decision", DecisionName(o.decision)}};
    if (!o.reason.empty()) s["reason"] = o.reason;
    if (!o.details.empty()) s["details"] = o.details;
    json m = json::object();
    for (const auto& [name, value] : o.metrics) m[name] = NumberOrNull(value);
    s["metrics"] = m;
    s["seconds"] = o.seconds;
    stages.push_back(s);
  }
  const std::string motion_rel = RelativeTo(seq.ref.motion_path, ctx.corpus_root);
  const std::string audio_rel = RelativeTo(seq.ref.audio_path, ctx.corpus_root);
  out.report = {
      {"id", seq.ref.id},
      {"split", seq.ref.split},
      {"speaker", seq.ref.speaker},
      {"speaker_id", seq.ref.speaker_id},
      {"emotion", seq.ref.emotion},
      {"source",
       {{"motion", motion_rel}, {"audio", audio_rel}, {"motion_sha256", seq.source_hash}}},
      {"frames", seq.frames()},
      {"fps", seq.fps()},
      {"decision", DecisionName(out.decision)},
      {"config_hash", ctx.config_hash},
      {"stages", stages}};

  if (rejection != nullptr) {
    out.report["reason"] = rejection->reason;
    out.row = {{"id", seq.ref.id},
               {"split", seq.ref.split},
               {"decision", DecisionName(rejection->decision)},
               {"stage", rejection->stage},
               {"reason", rejection->reason},
               {"details", rejection->details},
               {"frames", seq.frames()},
               {"metrics", MetricsJson(seq)}};
    return out;
  }

  // Kept: one sample per clean piece (the whole motion unless a stage trimmed it).
  std::vector<Piece> pieces;
  if (seq.keep_ranges.empty()) {
    pieces.push_back({0, seq.frames()});
  } else {
    for (const FrameRange& r : seq.keep_ranges) pieces.push_back({r.begin, r.end});
  }
  json samples = json::array();
  const bool has_robot = !seq.robot.empty() && seq.robot.frames() == seq.frames();
  const json metrics = MetricsJson(seq);
  for (size_t k = 0; k < pieces.size(); ++k) {
    const Piece& p = pieces[k];
    const std::string key =
        SampleKeyForPiece(seq.ref.id, static_cast<int>(k), static_cast<int>(pieces.size()));
    json meta = {
        {"key", key},
        {"id", seq.ref.id},
        {"fps", seq.fps()},
        {"frames", p.end - p.begin},
        {"duration_s", (p.end - p.begin) / seq.fps()},
        {"frame_offset", p.begin},
        {"time_offset_s", p.begin / seq.fps()},
        {"sample_rate", seq.audio.sample_rate},
        {"has_audio", seq.has_audio},
        {"split", seq.ref.split},
        {"speaker", seq.ref.speaker},
        {"speaker_id", seq.ref.speaker_id},
        {"emotion", seq.ref.emotion},
        {"source",
         {{"motion", motion_rel}, {"audio", audio_rel}, {"motion_sha256", seq.source_hash}}},
        {"robot", {{"name", ctx.robot_name}, {"hash", ctx.robot_hash}}},
        {"config_hash", ctx.config_hash},
        {"joint_names", ctx.joint_names},
        {"motion_layout", "rot6d[R(:,0) R(:,1)] (6) | dof (29) | root_pos (3)"},
        {"root_quat_order", "xyzw"},
        {"frame", "Z-up, X forward, Y left; metres, radians"},
        {"metrics", metrics}};
    json sample_row = {{"key", key},
                       {"frames", p.end - p.begin},
                       {"frame_offset", p.begin},
                       {"duration_s", (p.end - p.begin) / seq.fps()}};
    if (has_robot) {
      out.samples.push_back(EncodePiece(seq, ctx, p, key, meta));
      if (ctx.gmr_export && ctx.robot != nullptr) {
        out.side_files.emplace_back("gmr/" + key + ".npz",
                                    EncodeGmrNpz(seq.robot, p.begin, p.end, *ctx.robot));
      }
    }
    samples.push_back(sample_row);
  }
  out.row = {{"id", seq.ref.id},
             {"split", seq.ref.split},
             {"speaker", seq.ref.speaker},
             {"frames", seq.frames()},
             {"duration_s", seq.frames() / seq.fps()},
             {"samples", samples},
             {"metrics", metrics}};
  if (!has_robot) out.row["note"] = "no robot trajectory (the job has no retargeting stage)";
  out.report["samples"] = samples;
  return out;
}

}  // namespace ikeer::curation
