// A job file (YAML), fully validated: corpus, robot, stages and their parameters, outputs.
//
// Loading checks everything before any sequence is touched — unknown keys, wrong types, values
// out of range, unknown stages, missing `needs`, cycles — and reports every problem with file,
// line and key (ConfigError). `--set key.path=value` overrides are applied to the YAML tree first
// and validated like the file. Relative paths in the file resolve against the file's folder;
// relative paths given with --set resolve against the working directory.
//
// Layout (every key optional unless marked; `ikeer stages` lists stage parameters):
//
//   name: demo
//   corpus:   {format: beat2, path: <required>, splits: [...], speakers: [...], ids: [globs],
//              exclude_ids: [globs], limit: 0,
//              fps: 0}                                 # resample on load; 0 = keep the file's
//   (format: amass | bvh read folder trees; bvh also takes skeleton_map: <yaml> (required),
//    unit_m: <m per unit> or subject_height_m: <m>, up: +y, forward: +z)
//   robot: robots/unitree_g1_29dof/robot.yaml
//   retarget: {keypoint_map: keypoint_maps/g1_smplx.yaml,   # robot <- human correspondence
//              contact_max_step_m: 0.01, contact_height_band_m: 0.025,  # human foot contacts
//              ground_feet: true, pin_feet: true,        # grounded, pinned,
//              contact_ramp_s: 0.2,                        # ramped robot foot targets
//              root_smoothing_s: 0.2}                      # the inherited root orientation
//   human:    {body_model: ""}               # SMPL-X .npz; empty = built-in neutral skeleton
//   plugins:  [path/to/libmy_plugin.so]
//   stages:
//     - stage: human_plausibility             # registry name (required)
//       id: plausibility                      # optional, defaults to the stage name
//       needs: [load]                         # optional; default: the stage written before it
//       params: {max_float_s: 1.0}
//   output:   {dir: out/demo, shard_max_mb: 256, shard_max_samples: 0, write_audio: true,
//              reports: true, gmr_export: false, exports: [gmr_pkl, csv, tracking_npz],
//              tracking_fps: 50}
//
// `output.exports` (curation/exports/sample_exports.h) writes per-sample files that
// tracking-policy trainers read: gmr_npz (the same as gmr_export: true), gmr_pkl, csv,
// tracking_npz (resampled to tracking_fps).
//   run:      {threads: 0, progress: auto}
//   trim:     {policy: drop, min_piece_s: 4.0, margin_s: 0.5, max_depth: 3}
//
// `trim` decides what happens when a stage drops a sequence and names the frames at fault
// (StageResult::bad_frames): `drop` loses the whole sequence (the default, and the behaviour of
// stages that name no frames under either policy); `trim` cuts those frames out, widened by
// round(margin_s · fps) frames on each side, keeps the clean pieces of at least
// ceil(min_piece_s · fps) frames as separate samples, and runs that stage again and then the
// rest on each piece; a piece that is cut again counts one level deeper, and at `max_depth` a
// piece that still fails is dropped.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/core/diagnostics.h"
#include "curation/core/params.h"
#include "curation/core/stage_registry.h"

namespace ikeer::curation {

struct StageConfig {
  std::string id;     // unique within the job
  std::string stage;  // registry name
  std::vector<std::string> needs;
  Params params;
  int line = 0;  // where it was written (for messages)
};

struct CorpusConfig {
  std::string format;  // "beat2"
  std::string path;    // absolute
  std::vector<std::string> splits;
  std::vector<std::string> speakers;  // ids ("2") or names ("scott")
  std::vector<std::string> ids;       // glob patterns on sequence ids
  std::vector<std::string> exclude_ids;
  int64_t limit = 0;  // 0 = no limit (after selection, in id order)
  // The rate every sequence is resampled to on load (io/motion_resampling.h); 0 = the file's.
  double fps = 0;
  // bvh only: the skeleton map (absolute path; which source joint stands for which SMPL-X
  // joint) and how to read the files (units, axes: io::CorpusOptions).
  std::string skeleton_map;
  double unit_m = 0;
  double subject_height_m = 0;
  std::string up;
  std::string forward;
};

// The job's `retarget:` section: how the human maps onto the robot, for every stage at once.
struct RetargetConfig {
  // Absolute path of the keypoint map. Default: keypoint_maps/g1_smplx.yaml in the job's folder,
  // else in the configs folder the robot description lives in (<configs>/robots/<r>/robot.yaml).
  std::string keypoint_map;
  double contact_max_step_m = 0.01;      // largest foot joint step per frame at 30 fps (m)
  double contact_height_band_m = 0.025;  // largest distance from the joint's ground level (m)
  bool ground_feet = true;               // planted robot feet: sole on the floor, level
  bool pin_feet = true;                  // planted robot feet held still horizontally
  double root_smoothing_s = 0.2;         // the human root orientation low-passed over this long
  double contact_ramp_s = 0.2;           // contact weights ramp over this long around a change
};

struct OutputConfig {
  std::string dir;  // absolute; may be overridden by --out
  int64_t shard_max_bytes = 256ll << 20;
  int64_t shard_max_samples = 0;  // 0 = no limit
  bool write_audio = true;
  bool reports = true;
  bool gmr_export = false;  // also set by `exports: [gmr_npz]`
  // The other exports, known names in ExportFormatNames() order (gmr_npz is gmr_export).
  std::vector<std::string> exports;
  double tracking_fps = 50.0;
};

struct RunConfig {
  int64_t threads = 0;  // 0 = all cores
  std::string progress = "auto";
};

struct TrimConfig {
  std::string policy = "drop";  // "drop" | "trim"
  double min_piece_s = 4.0;
  double margin_s = 0.5;
  int64_t max_depth = 3;
  bool enabled() const { return policy == "trim"; }
  // Shortest kept piece and the margin, in frames at `fps` (see above).
  int MinPieceFrames(double fps) const;
  int MarginFrames(double fps) const;
};

struct JobConfig {
  std::string file;      // absolute path of the job file
  std::string base_dir;  // its folder
  std::string name;
  CorpusConfig corpus;
  std::string robot;                 // absolute path of robot.yaml, or empty
  RetargetConfig retarget;           // meaningful when robot is set
  std::string body_model;            // absolute path of an SMPL-X model .npz, or empty
  std::vector<std::string> plugins;  // absolute paths
  std::vector<StageConfig> stages;   // in execution (topological) order
  OutputConfig output;
  RunConfig run;
  TrimConfig trim;

  // The settings that decide what the outputs contain (everything but output.dir, threads,
  // progress), as canonical JSON; its SHA-256 is the config hash a resume must match. `trim` is
  // in it only under the trim policy, so jobs that do not use it keep their hash (and outputs).
  nlohmann::json SemanticJson() const;
  std::string Hash() const;
};

// Parses `file` with `overrides` ("key.path=value") applied, resolving stages against
// `registry` (plug-ins must already be loaded: OpenJob does both). `extensions` is handed to the
// stages' validate hooks (null: those hooks use their built-ins). Besides every key and value,
// it checks that each stage's needed products (StageInfo::needs_products) are made by a stage
// that runs before it. Throws ConfigError.
JobConfig LoadJobConfig(const std::string& file, const std::vector<std::string>& overrides,
                        const StageRegistry& registry, const Extensions* extensions = nullptr);

// Reads only the `plugins:` list (with overrides) so they can be loaded before validation.
std::vector<std::string> ReadPluginList(const std::string& file,
                                        const std::vector<std::string>& overrides);

// A config file's YAML with `--set key.path=value` overrides applied (problems into `d`, which
// throws for an unreadable file; `what` names the kind of file in messages, e.g. "job file").
YAML::Node LoadConfigYaml(const std::string& file, const std::vector<std::string>& overrides,
                          Diagnostics* d, const std::string& what);

// The `corpus:` section of `root` (a job's or an evaluation file's), every key checked, format
// rules included (a bvh corpus needs its skeleton map and unit; other formats refuse the bvh
// keys). Paths resolve against `base_dir` (values from --set: the working directory).
CorpusConfig ParseCorpusConfig(const YAML::Node& root, const std::string& base_dir, Diagnostics* d);

// The declared keys of the fixed sections, for docs and `ikeer stages --config-keys`.
const ParamDecls& CorpusDecls();
const ParamDecls& OutputDecls();
const ParamDecls& RunDecls();
const ParamDecls& TrimDecls();
const ParamDecls& RetargetDecls();

}  // namespace ikeer::curation
