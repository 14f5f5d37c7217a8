#include "curation/report_inputs.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "curation/run_layout.h"
#include "io/error.h"
#include "io/json_file.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

void CheckRow(const json& row, const std::string& where) {
  if (!row.is_object()) throw Error(where + ": expected a JSON object per line");
  if (!row.contains("id") || !row["id"].is_string()) {
    throw Error(where + ": row has no string \"id\"");
  }
  if (!row.contains("metrics")) return;
  const json& metrics = row["metrics"];
  if (!metrics.is_object()) throw Error(where + ": \"metrics\" is not an object");
  for (const auto& [stage, values] : metrics.items()) {
    if (!values.is_object()) {
      throw Error(where + ": metrics." + stage + " is not an object of metric values");
    }
  }
}

std::vector<json> ReadListing(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw Error(path.string() + ": cannot open (run `ikeer merge` on the folder first?)");
  }
  std::vector<json> rows;
  for (io::JsonLine& line : io::ReadJsonLines(path)) {
    CheckRow(line.value, line.where);
    rows.push_back(std::move(line.value));
  }
  return rows;
}

json ReadObject(const fs::path& path) {
  json j = io::ReadJsonFile(path);
  if (!j.is_object()) throw Error(path.string() + ": expected a JSON object");
  return j;
}

}  // namespace

const json& Member(const json& obj, const std::string& key) {
  static const json kNull;
  if (!obj.is_object()) return kNull;
  auto it = obj.find(key);
  return it == obj.end() ? kNull : *it;
}

double AsNumber(const json& v, const std::string& where) {
  if (v.is_null()) return 0;
  if (!v.is_number()) throw Error(where + ": expected a number, got " + v.dump());
  return v.get<double>();
}

int64_t AsCount(const json& v, const std::string& where) {
  return static_cast<int64_t>(std::llround(AsNumber(v, where)));
}

std::string AsString(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  return v.dump();
}

ReportInputs LoadReportInputs(const fs::path& out_dir) {
  const RunLayout layout{out_dir};
  std::error_code ec;
  if (!fs::is_directory(out_dir, ec)) throw Error(out_dir.string() + ": no such folder");
  ReportInputs in;
  in.out_dir = out_dir;
  in.run = ReadRunInfo(layout);
  const fs::path stats = out_dir / "stats.json";
  if (!fs::exists(stats, ec)) {
    throw Error(stats.string() + ": missing (run `ikeer merge " + out_dir.string() + "` first)");
  }
  in.stats = ReadObject(stats);
  in.manifest = ReadListing(out_dir / "manifest.jsonl");
  in.rejected = ReadListing(out_dir / "rejected.jsonl");
  // `ikeer workspace` outputs, when the folder has them.
  const fs::path svg = out_dir / "workspace" / "workspace.svg";
  if (fs::exists(svg, ec)) {
    std::ifstream f(svg, std::ios::binary);
    if (!f) throw Error(svg.string() + ": cannot open");
    std::stringstream ss;
    ss << f.rdbuf();
    std::string text = ss.str();
    // Inline: drop an XML declaration or comments before the element; the page stays
    // well-formed only if the file is exactly one <svg> element.
    const size_t begin = text.find("<svg");
    const size_t end = text.rfind("</svg>");
    if (begin == std::string::npos || end == std::string::npos || end < begin ||
        text.find_first_not_of(" \t\r\n", end + 6) != std::string::npos) {
      throw Error(svg.string() + ": not an <svg> element");
    }
    in.workspace_svg = text.substr(begin, end + 6 - begin);
  }
  const fs::path ws_json = out_dir / "workspace" / "workspace.json";
  if (fs::exists(ws_json, ec)) {
    in.workspace = ReadObject(ws_json);
  }
  return in;
}

}  // namespace ikeer::curation
