#include "curation/run_info.h"

#include <filesystem>
#include <map>
#include <system_error>

#include "curation/core/diagnostics.h"
#include "curation/job_config.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_file.h"

namespace ikeer::curation {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Flattens nested JSON into "a.b[2].c" -> value, to say what changed between two configs.
void Flatten(const json& j, const std::string& prefix, std::map<std::string, std::string>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
  } else if (j.is_array() && !j.empty() && (j[0].is_object() || j[0].is_array())) {
    for (size_t i = 0; i < j.size(); ++i) {
      Flatten(j[i], prefix + "[" + std::to_string(i) + "]", out);
    }
  } else {
    (*out)[prefix] = j.dump();
  }
}

const json& Required(const json& j, const char* key, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) throw Error(where + ": no \"" + key + "\" (not written by ikeer run?)");
  return *it;
}

std::string RequiredString(const json& j, const char* key, const std::string& where) {
  const json& v = Required(j, key, where);
  if (!v.is_string()) throw Error(where + ": \"" + key + "\" is not a string: " + v.dump());
  return v.get<std::string>();
}

}  // namespace

bool RunInfo::UsesTrimPolicy() const {
  return config.value("trim", json::object()).value("policy", "") == "trim";
}

RunInfo MakeRunInfo(const JobConfig& job, const std::string& robot_hash, int num_tasks) {
  RunInfo info;
  info.ikeer_version = IKEER_VERSION;
  info.config_hash = job.Hash();
  info.robot_hash = robot_hash;
  info.num_tasks = num_tasks;
  info.job_file = job.file;
  info.job_name = job.name;
  info.config = job.SemanticJson();
  return info;
}

json ToJson(const RunInfo& info) {
  return {{"ikeer_version", info.ikeer_version},
          {"config_hash", info.config_hash},
          {"robot_hash", info.robot_hash},
          {"num_tasks", info.num_tasks},
          {"job_file", info.job_file},
          {"job_name", info.job_name},
          {"config", info.config}};
}

RunInfo RunInfoFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) throw Error(where + ": expected a JSON object, got " + j.type_name());
  RunInfo info;
  info.ikeer_version = RequiredString(j, "ikeer_version", where);
  info.config_hash = RequiredString(j, "config_hash", where);
  info.robot_hash = RequiredString(j, "robot_hash", where);
  const json& tasks = Required(j, "num_tasks", where);
  if (!tasks.is_number_integer() || tasks.get<int64_t>() < 1 || tasks.get<int64_t>() > 1000000) {
    throw Error(where + ": \"num_tasks\" is not a whole number from 1 to 1000000: " + tasks.dump());
  }
  info.num_tasks = tasks.get<int>();
  info.job_file = RequiredString(j, "job_file", where);
  info.job_name = RequiredString(j, "job_name", where);
  info.config = Required(j, "config", where);
  if (!info.config.is_object()) {
    throw Error(where + ": \"config\" is not an object: " + info.config.dump());
  }
  return info;
}

bool IsRunFolder(const RunLayout& layout) {
  std::error_code ec;
  return fs::is_regular_file(layout.run_json(), ec);
}

RunInfo ReadRunInfo(const RunLayout& layout) {
  if (!IsRunFolder(layout)) throw Error(layout.root.string() + ": not a run folder (no run.json)");
  return RunInfoFromJson(io::ReadJsonFile(layout.run_json()), layout.run_json().string());
}

void CheckOrWriteRunInfo(const RunLayout& layout, const RunInfo& info, bool restart) {
  const fs::path path = layout.run_json();
  if (!fs::exists(path) || restart) {
    io::WriteFileAtomically(path, ToJson(info).dump(2) + "\n");
    return;
  }
  RunInfo old;
  try {
    old = ReadRunInfo(layout);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + "; use --restart to start this output folder over");
  }
  std::string why;
  auto compare = [&why](const char* key, const json& before, const json& after) {
    if (before != after)
      why += std::string("\n ") + key + ": " + before.dump() + " -> " + after.dump();
  };
  compare("ikeer_version", old.ikeer_version, info.ikeer_version);
  compare("config_hash", old.config_hash, info.config_hash);
  compare("robot_hash", old.robot_hash, info.robot_hash);
  compare("num_tasks", old.num_tasks, info.num_tasks);
  if (why.empty()) return;
  const std::string changes = DescribeChanges(old.config, info.config);
  throw ConfigError({{path.string(), 0, "",
                      "this output folder holds a run with different settings; refusing to "
                      "resume into it (use --restart to start over, or another --out):" +
                          why + (changes.empty() ? "" : "\n changed settings:" + changes)}});
}

std::string DescribeChanges(const json& before, const json& after) {
  std::map<std::string, std::string> a, b;
  Flatten(before, "", &a);
  Flatten(after, "", &b);
  std::string out;
  int n = 0;
  for (const auto& [k, v] : b) {
    auto it = a.find(k);
    if (it == a.end()) {
      out += "\n  " + k + ": (absent) -> " + v;
      ++n;
    } else if (it->second != v) {
      out += "\n  " + k + ": " + it->second + " -> " + v;
      ++n;
    }
    if (n >= 20) break;
  }
  for (const auto& [k, v] : a) {
    if (n >= 20) break;
    if (!b.count(k)) {
      out += "\n  " + k + ": " + v + " -> (absent)";
      ++n;
    }
  }
  return out;
}

}  // namespace ikeer::curation
