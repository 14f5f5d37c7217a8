#include "curation/view/view_page.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "curation/svg_chart.h"
#include "curation/view/viewer_assets.h"
#include "io/error.h"

namespace ikeer::curation::view {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadText(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path.string() + ": cannot read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

template <typename T>
std::string B64(const std::vector<T>& v) {
  return Base64(v.data(), v.size() * sizeof(T));
}

// JSON inside <script>: "</" would end the element early.
std::string ScriptSafe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

json Vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

// A metric value for JSON: NaN/inf as null.
json Clean(const json& metrics) {
  if (metrics.is_number_float() && !std::isfinite(metrics.get<double>())) return nullptr;
  if (metrics.is_object()) {
    json out = json::object();
    for (const auto& [k, v] : metrics.items()) out[k] = Clean(v);
    return out;
  }
  return metrics;
}

json RobotJson(const ViewRobot& r) {
  json parts = json::array();
  for (const ViewRobot::Part& p : r.parts) {
    if (p.mesh >= 0) {
      parts.push_back({{"link", p.link}, {"mesh", p.mesh}});
    } else {
      parts.push_back({{"link", p.link}, {"a", Vec(p.p_FA)}, {"b", Vec(p.p_FB)}, {"r", p.radius}});
    }
  }
  json meshes = json::array();
  for (size_t m = 0; m < r.meshes.size(); ++m) {
    meshes.push_back({{"file", r.mesh_files[m]},
                      {"positions", B64(r.meshes[m].positions)},
                      {"indices", B64(r.meshes[m].indices)}});
  }
  json markers = json::object();
  for (const auto& [name, m] :
       {std::pair{"pelvis", &r.marker_pelvis}, std::pair{"left_hand", &r.marker_left_hand},
        std::pair{"right_hand", &r.marker_right_hand}}) {
    if (m->link >= 0) markers[name] = {{"link", m->link}, {"p", Vec(m->p_FM)}};
  }
  return {{"name", r.name}, {"geometry", r.geometry}, {"links", r.links},
          {"parts", parts}, {"meshes", meshes},       {"markers", markers}};
}

json ListingJson(const ViewSample& s, int data_index) {
  return {{"key", s.key},
          {"id", s.id},
          {"split", s.split},
          {"speaker", s.speaker},
          {"frames", s.frames},
          {"fps", s.fps},
          {"duration_s", s.duration_s},
          {"frame_offset", s.frame_offset},
          {"metrics", Clean(s.metrics)},
          {"data", data_index >= 0 ? json("ikeer-sample-" + std::to_string(data_index)) : json()}};
}

json SampleJson(const ViewSample& s) {
  json series = json::array();
  for (const ViewSeries& v : s.series) {
    json j = {{"id", v.id},
              {"label", v.label},
              {"unit", v.unit},
              {"group", v.group},
              {"values", B64(v.values)}};
    if (!v.notes.empty()) {
      // Notes repeat (a joint name per frame): store a table and one index per frame.
      std::vector<std::string> table;
      std::vector<float> index;
      for (const std::string& n : v.notes) {
        size_t i = 0;
        while (i < table.size() && table[i] != n) ++i;
        if (i == table.size()) table.push_back(n);
        index.push_back(static_cast<float>(i));
      }
      j["note_table"] = table;
      j["notes"] = B64(index);
    }
    series.push_back(j);
  }
  json cuts = json::array();
  for (const ViewCut& c : s.cuts) {
    cuts.push_back({{"begin", c.begin},
                    {"end", c.end},
                    {"stage", c.stage},
                    {"reason", c.reason},
                    {"details", c.details}});
  }
  json pieces = json::array();
  for (const auto& [b, e] : s.pieces) pieces.push_back({b, e});
  json human = nullptr;
  if (s.human.missing.empty() && !s.human.p_W.empty()) {
    human = {
        {"names", s.human.names}, {"parents", s.human.parents}, {"positions", B64(s.human.p_W)}};
  }
  std::vector<float> contacts(s.contacts.begin(), s.contacts.end());
  return {{"key", s.key},
          {"frames", s.frames},
          {"fps", s.fps},
          {"poses", B64(s.poses)},
          {"contacts", B64(contacts)},
          {"series", series},
          {"human", human},
          {"human_missing", s.human.missing},
          {"cuts", cuts},
          {"pieces", pieces},
          {"frame_offset", s.frame_offset},
          {"source_frames", s.source_frames},
          {"audio_duration_s", s.audio_duration_s},
          {"audio", s.audio_wav.empty() ? json()
                                        : json("data:audio/wav;base64," +
                                               Base64(s.audio_wav.data(), s.audio_wav.size()))}};
}

}  // namespace

std::string Base64(const void* data, size_t bytes) {
  static const char kTable[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const unsigned char* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes; i += 3) {
    const uint32_t v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    out += kTable[v >> 18];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += kTable[v & 63];
  }
  if (i < bytes) {
    const uint32_t v = (p[i] << 16) | (i + 1 < bytes ? p[i + 1] << 8 : 0);
    out += kTable[v >> 18];
    out += kTable[(v >> 12) & 63];
    out += i + 1 < bytes ? kTable[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

ThreeJs FindThreeJs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("IKEER_THREE_DIR"); env && *env) dirs.emplace_back(env);
  dirs.emplace_back("/usr/share/javascript/three");
  std::string looked;
  for (const fs::path& d : dirs) {
    const fs::path three = d / "three.min.js";
    const fs::path orbit = d / "examples" / "js" / "controls" / "OrbitControls.js";
    std::error_code ec;
    if (fs::is_regular_file(three, ec) && fs::is_regular_file(orbit, ec)) {
      return {d, ReadText(three), ReadText(orbit)};
    }
    looked += (looked.empty() ? "" : ", ") + three.string();
  }
  throw Error("three.js not found (looked for " + looked +
              "; tools/install-deps installs Debian's libjs-three, or set IKEER_THREE_DIR)");
}

std::string RenderViewPage(const ViewRun& run, const ThreeJs& three) {
  json listing = json::array();
  std::string data_scripts;
  int data_index = 0;
  for (const ViewSample& s : run.samples) {
    listing.push_back(ListingJson(s, s.has_data ? data_index : -1));
    if (!s.has_data) continue;
    data_scripts += "<script type=\"application/json\" id=\"ikeer-sample-" +
                    std::to_string(data_index++) + "\">" + ScriptSafe(SampleJson(s).dump()) +
                    "</script>\n";
  }
  const json head = {{"title", run.title},
                     {"note", run.note},
                     {"robot", RobotJson(run.robot)},
                     {"samples", listing},
                     {"initial", run.initial}};
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  page += "<title>ikeer view: " + EscapeXml(run.title) + "</title>\n";
  page += "<style>\n" + std::string(kViewerCss) + "</style>\n</head>\n<body>\n";
  page += kViewerHtml;
  page += "<script type=\"application/json\" id=\"ikeer-run\">" + ScriptSafe(head.dump()) +
          "</script>\n";
  page += data_scripts;
  page += "<script>/* three.js r111 (MIT), from " + EscapeXml(three.dir.string()) + " */\n" +
          three.three + "\n</script>\n";
  page += "<script>\n" + three.orbit_controls + "\n</script>\n";
  page += "<script>\n" + std::string(kViewerJs) + "\n</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace ikeer::curation::view
