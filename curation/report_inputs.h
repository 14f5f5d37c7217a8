// The inputs of the run report (html_report.h), read and checked: a run folder's merged listings
// (run_layout.h, run_outputs.h) and the `ikeer workspace` outputs when present. Also the checked
// accessors the report's other parts use on stats.json-like objects.
//
//   const ReportInputs in = LoadReportInputs("demo_out/run");
//   const int64_t kept = AsCount(Member(Member(in.stats, "sequences"), "kept"), "stats.json: ...");
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/run_info.h"

namespace ikeer::curation {

// The parsed inputs of a report. Rows keep the order of the files (the merge sorts by id).
struct ReportInputs {
  std::filesystem::path out_dir;
  RunInfo run;                           // run.json
  nlohmann::json stats;                  // stats.json
  std::vector<nlohmann::json> manifest;  // manifest.jsonl rows (kept sequences)
  std::vector<nlohmann::json> rejected;  // rejected.jsonl rows (dropped and failed)
  // `ikeer workspace` outputs: the <svg> element of workspace/workspace.svg ("" when absent)
  // and workspace/workspace.json (null when absent).
  std::string workspace_svg;
  nlohmann::json workspace;
};

// Reads and checks a run folder. Throws ikeer::Error naming the path when it is not a run
// folder (no run.json; ReadRunInfo's errors for a bad one) or a listing is missing, and
// "<file>:<line>: ..." when a JSONL line is malformed or a row lacks what the report needs (a
// string "id", an object "metrics"), and when workspace/workspace.svg is not one <svg> element or
// workspace/workspace.json is not a JSON object.
ReportInputs LoadReportInputs(const std::filesystem::path& out_dir);

// Checked reads: a missing member counts as null (0 for numbers: older or partial stats), a
// member of the wrong type is an error naming `where`.
const nlohmann::json& Member(const nlohmann::json& obj, const std::string& key);
double AsNumber(const nlohmann::json& v, const std::string& where);
int64_t AsCount(const nlohmann::json& v, const std::string& where);
std::string AsString(const nlohmann::json& v);  // a string as is, null as "", else its JSON

}  // namespace ikeer::curation
