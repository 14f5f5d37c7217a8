#include "common/test_util.h"

#include <unistd.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "io/error.h"

namespace ikeer::testing {

std::string ErrorOf(const std::function<void()>& fn, const std::string& if_none) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return if_none;
}

ScratchDir::ScratchDir(const std::string& tag) {
  // PID + a counter keep parallel ctest processes apart without a random source.
  static int counter = 0;
  path_ =
      std::filesystem::temp_directory_path() /
      ("ikeer-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  if (std::getenv("IKEER_KEEP_TEST_FILES") == nullptr) std::filesystem::remove_all(path_, ec);
}

std::filesystem::path SourceDir() { return IKEER_SOURCE_DIR; }

std::filesystem::path SharedDir() {
  std::filesystem::path p = IKEER_SHARED_DIR;
  return std::filesystem::exists(p / "reference") ? p : std::filesystem::path();
}

std::filesystem::path IkeerBinary() { return IKEER_BINARY; }

CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("popen failed: " + command);
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    result.output.append(buffer.data(), n);
  }
  int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

CommandResult RunPython(const std::string& script, const std::string& args) {
  static int counter = 0;
  std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("ikeer-py-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".py");
  WriteTextFile(file, script);
  CommandResult r = RunCommand(std::string(IKEER_PYTHON) + " " + file.string() + " " + args);
  std::filesystem::remove(file);
  return r;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

std::string HexDecode(const std::string& hex) {
  std::string out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

void WriteTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << text;
}

std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace ikeer::testing
