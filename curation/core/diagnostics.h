// Collects configuration problems so a user sees all of them at once, each with its place.
//
// A config loader walks the whole job file, adds one entry per problem (file, line, key path,
// message) and throws `ConfigError` at the end if there was any: better than fixing one key per
// run on a cluster where each try waits in a queue.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "io/error.h"

namespace ikeer::curation {

struct Diagnostic {
  std::string file;  // may be empty (e.g. a --set override)
  int line = 0;      // 1-based; 0 = unknown
  std::string key;   // full key path, e.g. "stages[2].params.max_float_s"
  std::string message;
  std::string ToString() const;  // "demo.yaml:14: stages[2].params.max_float_s: must be ≤ 60"
};

class ConfigError : public Error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

class Diagnostics {
 public:
  Diagnostics() = default;
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}

  // Adds a problem located at `node` (its line is used when it has a mark).
  void Add(const YAML::Node& node, const std::string& key, const std::string& message);
  void Add(int line, const std::string& key, const std::string& message);
  bool empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  const std::string& file() const { return file_; }
  void set_file(std::string file) { file_ = std::move(file); }
  // Throws ConfigError listing every problem if there is at least one.
  void ThrowIfAny() const;

 private:
  std::string file_;
  std::vector<Diagnostic> items_;
};

}  // namespace ikeer::curation
