// Small helpers shared by the test executables: scratch folders, paths of the project's
// files and of the shared reference data, and running Debian's Python (numpy) as an oracle.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ikeer::testing {

// A fresh, empty folder under the system temp dir, removed when the object goes away.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The message of the ikeer::Error that `fn` throws, or `if_none` when it returns (any other
// exception propagates): for tests that assert what an error says.
std::string ErrorOf(const std::function<void()>& fn, const std::string& if_none = "");

// The project checkout (IKEER_SOURCE_DIR).
std::filesystem::path SourceDir();
// ../shared beside the checkout; empty path when it is not there (tests then skip).
std::filesystem::path SharedDir();
// Path of the built `ikeer` executable.
std::filesystem::path IkeerBinary();

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved
};
// Runs `command` through /bin/sh and captures its output.
CommandResult RunCommand(const std::string& command);
// Runs a Python script (with numpy available) given as source text; argv follows.
CommandResult RunPython(const std::string& script, const std::string& args = "");

// Splits at `sep`; a trailing separator gives a trailing empty field (like Python's str.split).
std::vector<std::string> Split(const std::string& s, char sep);
// "0aff" -> "\x0a\xff" (the Python oracles print bytes as hex).
std::string HexDecode(const std::string& hex);

void WriteTextFile(const std::filesystem::path& path, const std::string& text);
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace ikeer::testing
