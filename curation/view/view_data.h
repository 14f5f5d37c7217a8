// What the browser viewer (view_page.h) shows, computed in C++ so the page needs no kinematics
// of its own: the robot's drawn links (meshes or capsules, in each link's frame), and per
// sample the world pose of every drawn link at every frame (the project's FK), the scaled human
// targets, the speech, and the timeline's series and cuts.
//
//   ViewRobot robot = RobotFromMeshes(model, "meshes/");         // or RobotFromCapsules(...)
//   ViewSample s = LoadViewSample(run_dir, manifest_row, sample_row, description, robot);
//   s.human = ...;  s.series.push_back(...);                      // what the caller adds
//
// Frames: W world (Z up, metres, the shards' frame), F a drawn link's URDF frame.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/view/stl_mesh.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::curation::view {

// The robot as drawn: a list of link frames whose world poses are embedded per frame, and the
// geometry attached to them.
struct ViewRobot {
  struct Part {
    int link = 0;   // index into links
    int mesh = -1;  // index into meshes, or -1 for a capsule
    Eigen::Vector3f p_FA = Eigen::Vector3f::Zero(), p_FB = Eigen::Vector3f::Zero();  // capsule
    float radius = 0;
  };
  std::string name;
  std::string geometry;            // what the parts are, for the page ("meshes: DIR", ...)
  std::vector<std::string> links;  // drawn URDF links (model frames), their embedding order
  std::vector<int> frames;         // their model frame indices
  std::vector<Part> parts;
  std::vector<TriangleMesh> meshes;
  std::vector<std::string> mesh_files;  // file name per mesh
  // The points whose speeds make the motion energy E_m (the keypoint map's `energy` set, as
  // (body, p_BP)); empty: every drawn link's origin (a view without the job's map).
  std::vector<std::pair<int, Eigen::Vector3d>> energy_points;
  // Points the page marks with colour-coded spheres on request (tests, checks): a drawn link
  // (index into links, -1 = no marker) and the point in its frame. By default the pelvis marker
  // is the root link's origin and the hands have none; AddKeypointMarkers puts them where the
  // job's keypoint map tracks the human pelvis and wrists, so no robot's link names are needed.
  struct Marker {
    int link = -1;
    Eigen::Vector3f p_FM = Eigen::Vector3f::Zero();
  };
  Marker marker_pelvis, marker_left_hand, marker_right_hand;
};

// A capsule in a body's frame (retarget/collision_model.h gives them so; the caller converts).
struct BodyCapsule {
  int body = 0;
  Eigen::Vector3d p_BA, p_BB;
  double radius = 0;
};

// The drawn robot from the STL files in `dir`: a file belongs to the link whose name is its stem
// or, failing that, the longest link name the stem starts with followed by '_' (Unitree's
// torso_link_rev_1_0.STL). Files matching no link are ignored; a folder with no usable STL is an
// error naming it. Meshes are simplified by ClusterVertices(cell_m).
ViewRobot RobotFromMeshes(const retarget::RobotModel& model, const std::filesystem::path& dir,
                          double cell_m = 0.002);
// The drawn robot from capsules (the project's self-collision geometry).
ViewRobot RobotFromCapsules(const retarget::RobotModel& model,
                            const std::vector<BodyCapsule>& capsules, const std::string& source);

// Sets the markers to the tracked points of the keypoints of `map` whose SMPL-X joints are the
// pelvis, the left and the right wrist (the H1's forearm ends, the G1's and T1's wrists); a map
// without such a keypoint leaves that marker as it was. Adds the points' links to the drawn
// links when they are not drawn yet.
void AddKeypointMarkers(const retarget::RobotModel& model, const retarget::KeypointMap& map,
                        ViewRobot* robot);

// A per-frame series of the timeline.
struct ViewSeries {
  std::string id;     // "energy_motion", "energy_audio", "limit_proximity", ...
  std::string label;  // legend text
  std::string unit;
  std::string group;               // series of one group share a lane
  std::vector<float> values;       // one per frame; NaN = undefined there
  std::vector<std::string> notes;  // optional per-frame hover note ("" = none)
};

// The scaled human (retarget targets) of a sample: keypoint positions per frame in W.
struct ViewHuman {
  std::vector<std::string> names;
  std::vector<int> parents;  // keypoint index, -1 for the root
  std::vector<float> p_W;    // T × K × 3
  std::string missing;       // why there is none ("" = present)
};

// A range cut away from the sample's source sequence (reports/<id>.json `trim.cuts`).
struct ViewCut {
  int begin = 0, end = 0;  // source frames [begin, end)
  std::string stage, reason, details;
};

struct ViewSample {
  std::string key, id, split, speaker;
  int frames = 0;
  double fps = 30;
  double duration_s = 0;
  int frame_offset = 0;                               // of this piece in its source sequence
  int source_frames = 0;                              // the source sequence's length
  nlohmann::json metrics = nlohmann::json::object();  // the manifest row's {stage: {name: v}}
  bool has_data = false;                              // false: listed in the picker only
  std::vector<float> poses;  // T × links × 7: p_WF (x, y, z), quaternion of R_WF (x, y, z, w)
  std::vector<uint8_t> contacts;  // T × 2 (left, right) from <key>.contacts.npy
  std::vector<ViewSeries> series;
  ViewHuman human;
  std::vector<ViewCut> cuts;
  std::vector<std::pair<int, int>> pieces;  // kept pieces of the source, [begin, end)
  // Every piece each cut made (source frames), with the id of the stage that cut.
  std::vector<std::pair<std::string, std::pair<int, int>>> cut_pieces;
  std::string audio_wav;  // 16-bit PCM WAV of <key>.audio.wav ("" without audio)
  double audio_duration_s = 0;
};

// Reads sample `sample_row` (a manifest row's samples[] entry, or the row itself) of manifest
// row `row` from its shard, runs FK for every frame and computes the built-in series: E_m (the
// upper-body links' motion energy, retarget/metrics/energy_ncc.h), E_a (io::EnergyEnvelope of
// the sample's audio), joint-limit proximity, foot heights; reads cuts from reports/<id>.json.
// `per_frame`, when given, is called after each frame's FK (for the caller's own series, e.g.
// self-collision). Throws Error naming the shard and member when something is missing or
// malformed.
using FrameHook = std::function<void(int t, const retarget::RobotData<double>& data)>;
ViewSample LoadViewSample(const std::filesystem::path& run_dir, const nlohmann::json& row,
                          const nlohmann::json& sample_row, const retarget::RobotDescription& robot,
                          const ViewRobot& view_robot, const FrameHook& per_frame = nullptr);

// The listing entry only (picker), without reading the shard.
ViewSample ListedSample(const nlohmann::json& row, const nlohmann::json& sample_row);

// The (row, sample) pairs of a manifest, in manifest order (a row without samples[] is its own
// sample).
std::vector<std::pair<const nlohmann::json*, const nlohmann::json*>> ManifestSamples(
    const std::vector<nlohmann::json>& manifest);

// 16-bit PCM mono WAV bytes (what browsers play everywhere; half the size of float).
std::string EncodeWavPcm16(const std::vector<float>& samples, int sample_rate);

}  // namespace ikeer::curation::view
