#include "io/json_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "io/error.h"

namespace ikeer::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The whole file, or Error "<path>: cannot open: <reason>". A folder opens as a stream on
// Linux and reads as nothing, so it is refused by name.
std::string ReadWhole(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": cannot open: it is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(path.string() + ": read failed: " + std::strerror(errno));
  return text.str();
}

json Parse(std::string_view text, const std::string& where, const char* what) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw Error(where + ": " + what + " at byte " + std::to_string(e.byte) + ": " + e.what());
  }
}

}  // namespace

json ParseJson(std::string_view text, const std::string& where) {
  return Parse(text, where, "malformed JSON");
}

json ReadJsonFile(const fs::path& path) { return ParseJson(ReadWhole(path), path.string()); }

std::vector<JsonLine> ReadJsonLines(const fs::path& path) {
  const std::string text = ReadWhole(path);
  std::vector<JsonLine> rows;
  size_t begin = 0;
  for (int number = 1; begin < text.size(); ++number) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    std::string where = path.string() + ":" + std::to_string(number);
    json value = Parse(line, where, "malformed JSON line");
    rows.push_back({std::move(value), std::move(where)});
  }
  return rows;
}

}  // namespace ikeer::io
