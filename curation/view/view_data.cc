#include "curation/view/view_data.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <system_error>
#include <unordered_map>

#include "curation/run_layout.h"
#include "curation/sample_trajectory.h"
#include "io/audio.h"
#include "io/audio_features.h"
#include "io/error.h"
#include "io/json_file.h"
#include "io/npy.h"
#include "io/tar_writer.h"
#include "retarget/metrics/energy_ncc.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_kinematics.h"
#include "retarget/smplx_skeleton.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::curation::view {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int LinkSlot(const retarget::RobotModel& model, ViewRobot* robot, const std::string& link) {
  const int frame = model.FrameIndex(link);
  for (size_t i = 0; i < robot->frames.size(); ++i) {
    if (robot->frames[i] == frame) return static_cast<int>(i);
  }
  robot->frames.push_back(frame);
  robot->links.push_back(link);
  return static_cast<int>(robot->frames.size() - 1);
}

// The root link's origin marks the pelvis until a keypoint map says better.
void AddRootMarker(const retarget::RobotModel& model, ViewRobot* robot) {
  robot->marker_pelvis = {LinkSlot(model, robot, model.root_link()), Eigen::Vector3f::Zero()};
}

const json& Field(const json& obj, const char* key) {
  static const json kNull;
  if (!obj.is_object()) return kNull;
  auto it = obj.find(key);
  return it == obj.end() ? kNull : *it;
}

// Cuts and kept pieces of the sample's source sequence, from reports/<id>.json (absent report
// or no trim section: none).
void ReadCuts(const fs::path& run_dir, ViewSample* s) {
  const fs::path path = RunLayout{run_dir}.reports_dir() / (s->id + ".json");
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  const json report = io::ReadJsonFile(path);
  const json& trim = Field(report, "trim");
  const json& cuts = Field(trim, "cuts");
  if (!cuts.is_array()) return;
  for (const json& c : cuts) {
    const json& removed = Field(c, "removed_frames");
    if (!removed.is_array()) continue;
    auto text = [&c](const char* key) {
      const json& v = Field(c, key);
      return v.is_string() ? v.get<std::string>() : std::string();
    };
    auto range = [](const json& r) {
      return r.is_array() && r.size() == 2 && r[0].is_number_integer() && r[1].is_number_integer();
    };
    for (const json& r : removed) {
      if (!range(r))
        throw Error(path.string() + ": trim.cuts[].removed_frames: expected [begin, end]");
      s->cuts.push_back(
          {r[0].get<int>(), r[1].get<int>(), text("stage"), text("reason"), text("details")});
    }
    const json& all = Field(c, "pieces_frames");
    for (const json& p : all.is_array() ? all : json::array()) {
      if (range(p)) s->cut_pieces.push_back({text("stage"), {p[0].get<int>(), p[1].get<int>()}});
    }
    const json& depth = Field(c, "depth");
    if (!depth.is_number_integer() || depth.get<int>() == 0) {
      const json& pieces = Field(c, "pieces_frames");
      for (const json& p : pieces.is_array() ? pieces : json::array()) {
        if (range(p)) s->pieces.emplace_back(p[0].get<int>(), p[1].get<int>());
      }
    }
  }
}

}  // namespace

ViewRobot RobotFromMeshes(const retarget::RobotModel& model, const fs::path& dir, double cell_m) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string() + ": not a mesh folder");
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && ext == ".stl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ViewRobot robot;
  robot.name = model.name();
  robot.geometry = "meshes (" + std::to_string(files.size()) + " STL files)";
  for (const fs::path& file : files) {
    const std::string stem = file.stem().string();
    std::string link;
    if (model.HasFrame(stem)) {
      link = stem;
    } else {
      for (const retarget::RobotModel::Frame& f : model.frames()) {
        if (f.name.size() > link.size() && stem.size() > f.name.size() &&
            stem.compare(0, f.name.size(), f.name) == 0 && stem[f.name.size()] == '_') {
          link = f.name;
        }
      }
    }
    if (link.empty()) continue;
    TriangleMesh mesh = ClusterVertices(ReadStl(file), cell_m);
    ViewRobot::Part part;
    part.link = LinkSlot(model, &robot, link);
    part.mesh = static_cast<int>(robot.meshes.size());
    robot.parts.push_back(part);
    robot.meshes.push_back(std::move(mesh));
    robot.mesh_files.push_back(file.filename().string());
  }
  if (robot.parts.empty()) {
    throw Error(dir.string() + ": no STL file named after a link of robot " + model.name());
  }
  AddRootMarker(model, &robot);
  return robot;
}

ViewRobot RobotFromCapsules(const retarget::RobotModel& model,
                            const std::vector<BodyCapsule>& capsules, const std::string& source) {
  ViewRobot robot;
  robot.name = model.name();
  robot.geometry = "capsules (" + source + ")";
  for (const BodyCapsule& c : capsules) {
    const std::string& link = model.bodies().at(static_cast<size_t>(c.body)).link;
    ViewRobot::Part part;
    part.link = LinkSlot(model, &robot, link);
    // A body's own link frame is the body frame (X_BF = identity), so p_F = p_B.
    part.p_FA = c.p_BA.cast<float>();
    part.p_FB = c.p_BB.cast<float>();
    part.radius = static_cast<float>(c.radius);
    robot.parts.push_back(part);
  }
  AddRootMarker(model, &robot);
  return robot;
}

void AddKeypointMarkers(const retarget::RobotModel& model, const retarget::KeypointMap& map,
                        ViewRobot* robot) {
  const std::pair<const char*, ViewRobot::Marker*> wanted[] = {
      {"pelvis", &robot->marker_pelvis},
      {"left_wrist", &robot->marker_left_hand},
      {"right_wrist", &robot->marker_right_hand}};
  for (const auto& [joint, marker] : wanted) {
    const int index = map.KeypointTracking(retarget::SmplxJointIndex(joint));
    if (index < 0) continue;
    const retarget::Keypoint& k = map.keypoint(index);
    // The tracked point is given in its body's frame, which is the body's own link frame.
    const std::string& link = model.bodies().at(static_cast<size_t>(k.body)).link;
    *marker = {LinkSlot(model, robot, link), k.p_BP.cast<float>()};
  }
}

std::vector<std::pair<const json*, const json*>> ManifestSamples(
    const std::vector<json>& manifest) {
  std::vector<std::pair<const json*, const json*>> out;
  for (const json& row : manifest) {
    const json& samples = Field(row, "samples");
    if (samples.is_array() && !samples.empty()) {
      for (const json& s : samples) out.emplace_back(&row, &s);
    } else {
      out.emplace_back(&row, &row);
    }
  }
  return out;
}

ViewSample ListedSample(const json& row, const json& sample_row) {
  ViewSample s;
  s.id = row.value("id", "");
  s.key = sample_row.value("key", s.id);
  s.split = row.value("split", "");
  s.speaker = row.value("speaker", "");
  s.frames = sample_row.value("frames", row.value("frames", 0));
  s.duration_s = sample_row.value("duration_s", row.value("duration_s", 0.0));
  s.frame_offset = sample_row.value("frame_offset", row.value("frame_offset", 0));
  s.source_frames = s.frames;
  const json& trim = Field(row, "trim");
  if (trim.is_object()) s.source_frames = trim.value("source_frames", s.frames);
  if (s.duration_s > 0 && s.frames > 0) s.fps = s.frames / s.duration_s;
  if (row.contains("metrics") && row["metrics"].is_object()) s.metrics = row["metrics"];
  return s;
}

std::string EncodeWavPcm16(const std::vector<float>& samples, int sample_rate) {
  const uint32_t data_bytes = static_cast<uint32_t>(samples.size() * 2);
  std::string out;
  auto u32 = [&out](uint32_t v) {
    for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  auto u16 = [&out](uint16_t v) {
    out += static_cast<char>(v & 0xff);
    out += static_cast<char>(v >> 8);
  };
  out += "RIFF";
  u32(36 + data_bytes);
  out += "WAVEfmt ";
  u32(16);
  u16(1);  // PCM
  u16(1);  // mono
  u32(static_cast<uint32_t>(sample_rate));
  u32(static_cast<uint32_t>(sample_rate) * 2);
  u16(2);
  u16(16);
  out += "data";
  u32(data_bytes);
  // Scaled by 2^15 as libsndfile and browsers read 16-bit PCM back (x = n / 32768).
  for (const float x : samples) {
    const long n = std::clamp(std::lround(static_cast<double>(x) * 32768.0), -32768L, 32767L);
    u16(static_cast<uint16_t>(static_cast<int16_t>(n)));
  }
  return out;
}

ViewSample LoadViewSample(const fs::path& run_dir, const json& row, const json& sample_row,
                          const retarget::RobotDescription& robot, const ViewRobot& view_robot,
                          const FrameHook& per_frame) {
  ViewSample s = ListedSample(row, sample_row);
  const std::string shard = sample_row.value("shard", row.value("shard", ""));
  if (shard.empty()) throw Error("manifest row " + s.id + ": sample " + s.key + " names no shard");
  const fs::path path = RunLayout{run_dir}.shards_dir() / shard;
  const std::string where = path.string() + ": sample " + s.key;
  std::unordered_map<std::string, std::string> members;
  for (auto& [name, bytes] : io::ReadTar(path.string())) {
    if (name.compare(0, s.key.size() + 1, s.key + ".") == 0) {
      members[name.substr(s.key.size() + 1)] = std::move(bytes);
    }
  }
  auto member = [&](const char* name) -> const std::string& {
    auto it = members.find(name);
    if (it == members.end()) throw Error(where + ": no member " + s.key + "." + name);
    return it->second;
  };
  const json meta = io::ParseJson(member("json"), where + ".json");
  s.fps = meta.value("fps", 0.0);
  if (!(s.fps > 0)) throw Error(where + ".json: no positive fps");
  const retarget::RobotModel& model = robot.model;
  if (meta.value("joint_names", std::vector<std::string>{}) != robot.joint_names) {
    throw Error(where + ".json: joint_names differ from robot " + robot.name + "'s joints");
  }
  const io::NpyArray pos = io::ParseNpy(member("root_pos.npy"), where + ".root_pos.npy");
  const int T = static_cast<int>(pos.ndim() == 2 ? pos.shape[0] : 0);
  s.frames = T;
  s.duration_s = T / s.fps;
  s.frame_offset = meta.value("frame_offset", s.frame_offset);
  const json& trim = Field(meta, "trim");
  s.source_frames = trim.is_object() ? trim.value("source_frames", T) : T;
  const io::NpyArray quat = io::ParseNpy(member("root_quat.npy"), where + ".root_quat.npy");
  const io::NpyArray dof = io::ParseNpy(member("dof.npy"), where + ".dof.npy");
  const io::NpyArray contacts = io::ParseNpy(member("contacts.npy"), where + ".contacts.npy");
  const retarget::RobotTrajectory traj =
      SampleTrajectory(pos, quat, dof, T, model.num_q(), s.fps, where);
  CheckSampleShape(contacts, T, 2, where + ".contacts.npy");
  if (T < 2) throw Error(where + ": fewer than 2 frames");
  for (const double c : contacts.ToDoubles("contacts")) s.contacts.push_back(c != 0 ? 1 : 0);

  // FK of every frame: the drawn links' poses, the upper-body links (E_m), the soles.
  const size_t L = view_robot.frames.size();
  const size_t E = view_robot.energy_points.empty() ? L : view_robot.energy_points.size();
  s.poses.resize(static_cast<size_t>(T) * L * 7);
  Eigen::MatrixXd upper_W(T, 3 * static_cast<Eigen::Index>(E));  // p_WE − p_WR
  ViewSeries proximity{
      "limit_proximity", "joint-limit proximity (1 = at a limit)", "", "limits", {}, {}};
  std::vector<ViewSeries> feet;
  for (const retarget::FootDescription& f : robot.feet) {
    feet.push_back({"foot_height_" + f.name, f.name + " sole height", "m", "feet", {}, {}});
  }
  const retarget::TrajectoryFk fk(model, traj);
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d p_WR = traj.p_WR.row(t).transpose();
    const retarget::RobotData<double>& data = fk.frame(t);
    const Eigen::VectorXd q_t = traj.q.row(t).transpose();
    if (per_frame) per_frame(t, data);
    for (size_t l = 0; l < L; ++l) {
      const retarget::Pose<double> X_WF = retarget::FramePose(model, data, view_robot.frames[l]);
      Eigen::Quaterniond quat_WF(X_WF.R);
      quat_WF.normalize();
      float* o = &s.poses[(static_cast<size_t>(t) * L + l) * 7];
      o[0] = static_cast<float>(X_WF.p.x());
      o[1] = static_cast<float>(X_WF.p.y());
      o[2] = static_cast<float>(X_WF.p.z());
      o[3] = static_cast<float>(quat_WF.x());
      o[4] = static_cast<float>(quat_WF.y());
      o[5] = static_cast<float>(quat_WF.z());
      o[6] = static_cast<float>(quat_WF.w());
    }
    for (size_t i = 0; i < E; ++i) {
      const Eigen::Vector3d p_WE =
          view_robot.energy_points.empty()
              ? retarget::FramePose(model, data, view_robot.frames[i]).p
              : Eigen::Vector3d(data.X_WB[view_robot.energy_points[i].first] *
                                view_robot.energy_points[i].second);
      // Pelvis-relative (world axes), as upper_body_energy.h measures E_m for the loss and
      // the metrics, so the plotted E_m is the one they report.
      upper_W.block<1, 3>(t, 3 * static_cast<Eigen::Index>(i)) = (p_WE - p_WR).transpose();
    }
    // Proximity: the joint nearest its limit, as |q − mid| / half-range (0 mid, 1 at a limit).
    double worst = 0;
    int worst_j = -1;
    for (int j = 0; j < model.num_q(); ++j) {
      const auto& joint = model.joint(j);
      if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper) ||
          !(joint.upper > joint.lower)) {
        continue;
      }
      const double half = 0.5 * (joint.upper - joint.lower);
      const double v = std::abs(q_t(j) - (joint.lower + half)) / half;
      if (v > worst) worst = v, worst_j = j;
    }
    proximity.values.push_back(static_cast<float>(worst));
    proximity.notes.push_back(worst_j >= 0 ? model.joint(worst_j).name : "");
    for (size_t f = 0; f < robot.feet.size(); ++f) {
      double z = std::numeric_limits<double>::infinity();
      for (const int point : robot.feet[f].contact_points) z = std::min(z, data.p_WP[point].z());
      if (robot.feet[f].contact_points.empty()) {
        z = std::min(data.p_WP[robot.feet[f].toe].z(), data.p_WP[robot.feet[f].heel].z());
      }
      feet[f].values.push_back(static_cast<float>(z));
    }
  }
  const Eigen::VectorXd energy_m = retarget::MotionEnergy(upper_W, s.fps);
  ViewSeries em{
      "energy_motion", "E_m (upper-body links, pelvis-relative)", "m/s", "energy", {}, {}};
  for (int t = 0; t < T; ++t) em.values.push_back(static_cast<float>(energy_m(t)));
  s.series.push_back(std::move(em));

  auto audio_it = members.find("audio.wav");
  if (audio_it != members.end() && meta.value("has_audio", true)) {
    const io::Audio audio = io::DecodeAudio(audio_it->second, where + ".audio.wav", 0);
    s.audio_wav = EncodeWavPcm16(audio.samples, audio.sample_rate);
    s.audio_duration_s = audio.duration_s();
    const Eigen::VectorXd energy_a = io::EnergyEnvelope(io::MelPowerAtFrames(audio, T, s.fps));
    ViewSeries ea{"energy_audio", "E_a (log mel energy)", "", "energy", {}, {}};
    for (int t = 0; t < T; ++t) ea.values.push_back(static_cast<float>(energy_a(t)));
    s.series.push_back(std::move(ea));
  }
  s.series.push_back(std::move(proximity));
  for (ViewSeries& f : feet) s.series.push_back(std::move(f));
  ReadCuts(run_dir, &s);
  if (s.pieces.empty()) s.pieces.emplace_back(s.frame_offset, s.frame_offset + T);
  s.has_data = true;
  return s;
}

}  // namespace ikeer::curation::view
