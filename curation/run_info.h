// run.json: what a run folder holds a run of — the ikeer version, the config and robot hashes,
// the number of tasks, the job file and name, and the job's settings (JobConfig::SemanticJson).
// The one owner of its schema: the runner writes it once (the first task to start) and checks
// every later start against it; merge, status, report, submit, eval, workspace and the viewer
// read it through ReadRunInfo.
//
//   const RunLayout layout{out};
//   if (!IsRunFolder(layout)) ...;            // no run.json
//   const RunInfo run = ReadRunInfo(layout);  // Error naming run.json and the key on bad input
//   for (int task = 0; task < run.num_tasks; ++task) ...
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "curation/run_layout.h"

namespace ikeer::curation {

struct JobConfig;

struct RunInfo {
  std::string ikeer_version;
  std::string config_hash;  // JobConfig::Hash(): a resume must match it
  std::string robot_hash;   // of the robot's files ("" for a job without robot)
  int num_tasks = 1;        // the run's array size (every task must agree)
  std::string job_file;     // absolute path of the job file
  std::string job_name;
  nlohmann::json config = nlohmann::json::object();  // JobConfig::SemanticJson()

  // The job's trim policy is on (the config has `trim` only then; job_config.h).
  bool UsesTrimPolicy() const;
};

// The run.json of `job` run by this ikeer as `num_tasks` tasks on robot files of `robot_hash`.
RunInfo MakeRunInfo(const JobConfig& job, const std::string& robot_hash, int num_tasks);

// run.json's content (an object with exactly the members above; nlohmann orders them by name).
nlohmann::json ToJson(const RunInfo& info);

// Checks and converts; Error "<where>: <problem>" names the member that is missing or of the
// wrong type (`where` is usually run.json's path).
RunInfo RunInfoFromJson(const nlohmann::json& j, const std::string& where);

// The folder holds a run (its run.json exists).
bool IsRunFolder(const RunLayout& layout);

// Reads OUT/run.json. Throws Error "<OUT>: not a run folder (no run.json)" when absent, the JSON
// reader's error naming the file when unreadable or malformed, and RunInfoFromJson's when a
// member is missing or wrong.
RunInfo ReadRunInfo(const RunLayout& layout);

// A run's run.json is written once by the first task to start (atomically, never overwritten
// unless `restart`) and checked by every later start: the version, config and robot hashes and
// the number of tasks must be the same, or ConfigError names each that differs and the changed
// settings (up to 20, as "a.b[2].c: old -> new"). An unreadable run.json is an Error saying to
// use --restart.
void CheckOrWriteRunInfo(const RunLayout& layout, const RunInfo& info, bool restart);

// What differs between two configs, flattened to "a.b[2].c": one "\n  key: old -> new" line
// per changed, added ("(absent) -> new") or removed ("old -> (absent)") setting, at most 20.
std::string DescribeChanges(const nlohmann::json& before, const nlohmann::json& after);

}  // namespace ikeer::curation
