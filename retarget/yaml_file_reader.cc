#include "retarget/yaml_file_reader.h"

#include <cmath>

#include "io/error.h"
#include "io/yaml_limits.h"
#include "io/yaml_repeated_keys.h"

namespace ikeer::retarget {

void YamlFileReader::Fail(const std::string& key, const std::string& problem) const {
  throw Error(what_ + " " + path_.string() + ": " + key + ": " + problem);
}

YAML::Node YamlFileReader::Load() const {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path_.string());
  } catch (const YAML::BadFile&) {
    throw Error(what_ + " " + path_.string() + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw Error(what_ + " " + path_.string() + ": not valid YAML: " + e.what());
  }
  if (const std::string problem = io::YamlSizeProblem(root); !problem.empty()) {
    throw Error(what_ + " " + path_.string() + ": " + problem);
  }
  if (const auto repeated = io::FindRepeatedYamlKey(root)) {
    Fail(repeated->path, io::RepeatedKeyProblem(*repeated));
  }
  return root;
}

void YamlFileReader::CheckKeys(const YAML::Node& map, const std::string& where,
                               const std::set<std::string>& allowed) const {
  if (!map.IsMap()) Fail(where, "must be a mapping");
  for (const auto& entry : map) {
    const std::string key = Key(entry.first, where);
    if (allowed.count(key) == 0) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(where.empty() ? key : where + "." + key, "unknown key (allowed: " + list + ")");
    }
  }
}

YAML::Node YamlFileReader::Require(const YAML::Node& map, const std::string& where,
                                   const std::string& key) const {
  const YAML::Node node = map[key];
  if (!node) Fail(where.empty() ? key : where + "." + key, "missing");
  return node;
}

std::string YamlFileReader::Key(const YAML::Node& key, const std::string& where) const {
  if (!key.IsScalar()) Fail(where.empty() ? "(top level)" : where, "keys must be plain names");
  return key.Scalar();
}

std::string YamlFileReader::String(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) Fail(key, "must be a string");
  const std::string s = node.as<std::string>();
  if (s.empty()) Fail(key, "must not be empty");
  return s;
}

double YamlFileReader::Number(const YAML::Node& node, const std::string& key) const {
  double v = 0.0;
  try {
    if (!node.IsScalar()) Fail(key, "must be a number");
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, "must be a number");
  }
  if (!std::isfinite(v)) Fail(key, "must be finite");
  return v;
}

Eigen::Vector3d YamlFileReader::Vector3(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence() || node.size() != 3) Fail(key, "must be a list of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    try {
      v(i) = node[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(key + "[" + std::to_string(i) + "]", "must be a number");
    }
  }
  return v;
}

std::vector<std::string> YamlFileReader::StringList(const YAML::Node& node,
                                                    const std::string& key) const {
  if (!node.IsSequence()) Fail(key, "must be a list of names");
  std::vector<std::string> out;
  for (size_t i = 0; i < node.size(); ++i) {
    out.push_back(String(node[i], key + "[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace ikeer::retarget
