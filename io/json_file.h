// Reading JSON and JSON Lines files (and JSON text taken out of a file, such as a shard
// member) with errors that say where: the file, the line of a JSONL file, and nlohmann's own
// message with the byte at which parsing stopped. The one JSON reader of the project: run.json,
// stats.json, the listings, per-sequence reports, workspace and cache manifests all go
// through it. (What ikeer itself serialises in memory, such as ledger payloads, is parsed with
// nlohmann::json::parse directly: a failure there is a bug, not bad input.)
//
//   const nlohmann::json stats = io::ReadJsonFile(out / "stats.json");
//   for (const io::JsonLine& row : io::ReadJsonLines(out / "manifest.jsonl")) {
//     Check(row.value.is_object(), row.where + ": expected a JSON object");
//   }
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::io {

// Parses `text` as one JSON value. Throws Error "<where>: malformed JSON at byte N: <nlohmann's
// message>" (N counts from 1, as nlohmann's does).
nlohmann::json ParseJson(std::string_view text, const std::string& where);

// Reads `path` whole and parses it. Throws Error "<path>: cannot open: <reason>" when it cannot
// be read (missing, a folder, no permission) and the ParseJson error naming `path` otherwise.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

// One value of a JSON Lines file and where it stands ("<path>:<line>", lines counted from 1).
struct JsonLine {
  nlohmann::json value;
  std::string where;
};

// Reads a JSON Lines file: one JSON value per line. A trailing '\r' is dropped, and a line
// that is empty or only spaces and tabs is skipped (but counted, so later line numbers are the
// file's). Throws the ReadJsonFile error when the file cannot be read, and
// "<path>:<line>: malformed JSON line at byte N: <nlohmann's message>" for a bad line.
std::vector<JsonLine> ReadJsonLines(const std::filesystem::path& path);

}  // namespace ikeer::io
