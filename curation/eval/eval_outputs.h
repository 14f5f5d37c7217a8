// What `ikeer eval` writes from an EvalTable (eval_table.h): OUT/eval.json (machine-readable),
// OUT/eval.md (the table in Markdown, with units, conventions and the command) and the
// "Evaluation" section of OUT/report.html (curation/html_report.h extra section).
//
// eval.json:
//   {"name", "command", "corpus", "align_mode", "sequences", "samples", "frames", "motion_fps",
//    "excluded": {"not_kept_by_all", "different_pieces"}, "ids": [...],
//    "human": {"align", "align_links", "ncc", "diversity", "align_scored", "align_skipped"},
//    "units": {key: unit}, "definitions": {key: text},
//    "variants": [{"label", "job", "g_mpjpe", "foot_contact_distance", "skating_velocity",
//                  "align", "ncc", "jerk", "joint_violation", "diversity", "fps", "fps_source",
//                  the feasibility keys (FeasibilityKeys(): "penetration_ground_duration", ...,
//                  "zmp_margin_max"),
//                  "units": {key: unit}, "sequences", "frames", "align_scored", "align_skipped",
//                  "run": {"kept", "dropped", "failed"}}, ...]}
//   Undefined values (NaN) are null. Everything but `fps` / `fps_source` is a pure function of
//   the table and the description: the same evaluation gives the same bytes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/eval/eval_table.h"

namespace ikeer::curation {

// What the outputs say about how the table was made.
struct EvalDescription {
  std::string name;
  std::string command;                 // e.g. "ikeer eval configs/eval.yaml"
  std::string corpus;                  // the corpus folder
  std::vector<std::string> job_files;  // per row of the table, as written in the evaluation file
  int threads = 0;                     // worker threads of the runs (0 = all cores)
};

nlohmann::json EvalJson(const EvalTable& table, const EvalDescription& description);
std::string EvalMarkdown(const EvalTable& table, const EvalDescription& description);
// Body markup of the report's "Evaluation" section (well-formed, every text escaped). Links to
// each variant's own report as variants/<label>/report.html, relative to OUT.
std::string EvalHtmlSection(const EvalTable& table, const EvalDescription& description);

}  // namespace ikeer::curation
