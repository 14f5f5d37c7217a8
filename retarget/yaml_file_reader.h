// Strict reading of the project's own YAML description files (robot.yaml, keypoint maps):
// every failure is an Error "<what> <file>: <key>: <problem>", so a typo names its place.
//
// Job files are validated differently (curation::Diagnostics collects every problem at once);
// these descriptions are small and fail at the first problem.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace ikeer::retarget {

class YamlFileReader {
 public:
  // `what` names the kind of file in messages, e.g. "robot description".
  YamlFileReader(std::filesystem::path path, std::string what)
      : path_(std::move(path)), what_(std::move(what)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const;
  YAML::Node Load() const;
  // Fails unless `map` is a mapping whose keys are all in `allowed`.
  void CheckKeys(const YAML::Node& map, const std::string& where,
                 const std::set<std::string>& allowed) const;
  YAML::Node Require(const YAML::Node& map, const std::string& where, const std::string& key) const;
  // A mapping key: a plain (scalar) name; `where` is the mapping's key path. (A complex key,
  // `? [a, b]: x`, would otherwise escape as yaml-cpp's "bad conversion".)
  std::string Key(const YAML::Node& key, const std::string& where) const;
  std::string String(const YAML::Node& node, const std::string& key) const;  // non-empty
  double Number(const YAML::Node& node, const std::string& key) const;       // finite
  Eigen::Vector3d Vector3(const YAML::Node& node, const std::string& key) const;
  std::vector<std::string> StringList(const YAML::Node& node, const std::string& key) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::string what_;
};

}  // namespace ikeer::retarget
