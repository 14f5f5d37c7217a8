// The per-sample exports that tracking-policy trainers read directly (`output.exports`), written
// beside the shards for every kept sample, one file per format:
//
//   format         file (relative to OUT)               reader                    layout
//   gmr_npz        gmr/<key>.npz                        (ikeer's GMR-keyed npz)   gmr_npz.h
//   gmr_pkl        exports/gmr_pkl/<key>.pkl            MimicKit gmr_to_mimickit,  gmr_pickle.h
//                                                       Legged Lab, TWIST
//   csv            exports/csv/<key>.csv                mjlab / BeyondMimic        retargeted_csv.h
//                                                       csv_to_npz, LAFAN1 tools
//   tracking_npz   exports/tracking_npz/<key>.npz       mjlab / BeyondMimic tracking_motion.h
//                                                       tracking (motion_file)
//
// The files are side files of the sample (EncodedSequence::side_files): the engine writes them
// atomically before the ledger commits the sequence, so a killed run redoes them with the
// sequence and a resumed run leaves each exactly once, byte-identical. The manifest's sample
// entry lists them: "exports": {"<format>": "<file>", ...}.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "curation/exports/model_order.h"

namespace ikeer::retarget {
struct RobotDescription;
struct RobotTrajectory;
}  // namespace ikeer::retarget

namespace ikeer::curation {

// The names `output.exports` accepts, in the order files are listed.
const std::vector<std::string>& ExportFormatNames();
bool IsExportFormat(const std::string& name);

// Where format `format` puts the export of sample `key`, relative to the output folder.
std::string ExportPath(const std::string& format, const std::string& key);

struct ExportSettings {
  std::vector<std::string> formats;  // known names, in ExportFormatNames() order, unique
  double tracking_fps = 50.0;
  ModelOrder order;  // the simulator's body / joint order (filled when a robot is given)
  bool any() const { return !formats.empty(); }
};

// `formats` from output.exports, plus gmr_npz when `gmr_export` (the older switch). The model
// order is read from the robot's URDF once here, when an export needs it and a robot is set.
ExportSettings MakeExportSettings(const std::vector<std::string>& formats, bool gmr_export,
                                  double tracking_fps, const retarget::RobotDescription* robot);

// Removes what a killed run left half-written in the export folders under `out`
// (io::WriteFileAtomically's ".<key>.<ext>.tmp-<pid>-<n>" files) for the sequences `ids` that
// this task is about to process — only those, since other tasks of a sharded run may be writing
// theirs right now. Finished files stay: they are rewritten, byte-identically, when their sequence
// is redone.
void RemoveStaleExportTemporaries(const std::filesystem::path& out,
                                  const std::vector<std::string>& ids);

// Encodes the exports of frames [begin, end) of `trajectory` as sample `key`: appends (file,
// bytes) pairs to `files` and returns the manifest's {format: file} object.
nlohmann::json EncodeSampleExports(const retarget::RobotTrajectory& trajectory, int begin, int end,
                                   const std::string& key, const ExportSettings& settings,
                                   const retarget::RobotDescription& robot,
                                   std::vector<std::pair<std::string, std::string>>* files);

}  // namespace ikeer::curation
