#include "curation/exports/sample_exports.h"

#include <algorithm>
#include <set>

#include "curation/exports/gmr_npz.h"
#include "curation/exports/gmr_pickle.h"
#include "curation/exports/retargeted_csv.h"
#include "curation/exports/tracking_motion.h"
#include "io/error.h"

namespace ikeer::curation {

const std::vector<std::string>& ExportFormatNames() {
  static const std::vector<std::string> names = {"gmr_npz", "gmr_pkl", "csv", "tracking_npz"};
  return names;
}

bool IsExportFormat(const std::string& name) {
  const auto& names = ExportFormatNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string ExportPath(const std::string& format, const std::string& key) {
  if (format == "gmr_npz") return "gmr/" + key + ".npz";  // where output.gmr_export put it
  if (format == "gmr_pkl") return "exports/gmr_pkl/" + key + ".pkl";
  if (format == "csv") return "exports/csv/" + key + ".csv";
  if (format == "tracking_npz") return "exports/tracking_npz/" + key + ".npz";
  throw Error("unknown export format '" + format + "'");
}

ExportSettings MakeExportSettings(const std::vector<std::string>& formats, bool gmr_export,
                                  double tracking_fps, const retarget::RobotDescription* robot) {
  ExportSettings s;
  s.tracking_fps = tracking_fps;
  for (const std::string& name : ExportFormatNames()) {
    const bool wanted = std::find(formats.begin(), formats.end(), name) != formats.end() ||
                        (name == "gmr_npz" && gmr_export);
    if (wanted) s.formats.push_back(name);
  }
  for (const std::string& f : formats)
    Check(IsExportFormat(f), "unknown export format '" + f + "'");
  if (robot != nullptr && s.any()) s.order = SimulatorModelOrder(*robot);
  return s;
}

void RemoveStaleExportTemporaries(const std::filesystem::path& out,
                                  const std::vector<std::string>& ids) {
  namespace fs = std::filesystem;
  const std::set<std::string> mine(ids.begin(), ids.end());
  // ".<key>.<ext>.tmp-<pid>" with key = <id> or <id>_partNN[_partNN...] (ids have no dots).
  auto owned = [&](const std::string& name) {
    if (name.size() < 2 || name[0] != '.' || name.find(".tmp-") == std::string::npos) return false;
    std::string key = name.substr(1, name.find('.', 1) - 1);
    while (true) {
      if (mine.count(key)) return true;
      const size_t part = key.rfind("_part");
      if (part == std::string::npos) return false;
      key.resize(part);
    }
  };
  for (const std::string& format : ExportFormatNames()) {
    const fs::path dir = (out / ExportPath(format, "x")).parent_path();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (owned(e.path().filename().string())) fs::remove(e.path(), ec);
    }
  }
}

nlohmann::json EncodeSampleExports(const retarget::RobotTrajectory& r, int begin, int end,
                                   const std::string& key, const ExportSettings& settings,
                                   const retarget::RobotDescription& robot,
                                   std::vector<std::pair<std::string, std::string>>* files) {
  nlohmann::json listing = nlohmann::json::object();
  for (const std::string& format : settings.formats) {
    std::string bytes;
    if (format == "gmr_npz") {
      bytes = EncodeGmrNpz(r, begin, end, robot);
    } else if (format == "gmr_pkl") {
      bytes = EncodeGmrPickle(r, begin, end, robot, settings.order);
    } else if (format == "csv") {
      bytes = EncodeRetargetedCsv(r, begin, end);
    } else {
      bytes = EncodeTrackingNpz(
          ComputeTrackingMotion(r, begin, end, robot, settings.order, settings.tracking_fps));
    }
    const std::string path = ExportPath(format, key);
    files->emplace_back(path, std::move(bytes));
    listing[format] = path;
  }
  return listing;
}

}  // namespace ikeer::curation
