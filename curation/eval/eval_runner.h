// `ikeer eval CONFIG`: runs every retargeting variant of an evaluation file (eval_config.h) on
// one corpus and writes the comparison table (eval_table.h, eval_outputs.h).
//
//   OUT/variants/<label>/   each variant's run folder (an ordinary run: shards, manifest,
//                           reports, report.html); resumed like `ikeer run` when it exists
//   OUT/eval.json           the table, machine-readable
//   OUT/eval.md             the table in Markdown, with units, conventions and the command
//   OUT/report.html         the first variant's run report plus an "Evaluation" section
//
// Order of work: the evaluation file and *every* variant's job file (plug-ins, stages,
// parameters, robot), the corpus and each existing variant folder's settings are checked first,
// so a configuration problem anywhere stops the evaluation (ConfigError) before any run starts.
// Then each variant runs in-process (RunJob) with the evaluation's corpus in place of its own
// (the `--set corpus.*` overrides of CorpusOverrides), then the table is computed.
//
// Frames per second: from work actually done. When a variant's run processed sequences in this
// evaluation, fps = frames processed ÷ wall time of that RunJob (fps_source "run"; all
// threads). When the run was already complete (nothing to time), fps = frames ÷ stage seconds
// summed over workers from its stats.json (fps_source "stats": one worker's rate, stage time
// only), and the outputs mark it. fps is the only part of the outputs that changes between two
// evaluations of the same inputs.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "curation/core/stage_registry.h"
#include "curation/eval/eval_table.h"
#include "curation/runner.h"

namespace ikeer::curation {

struct EvalOptions {
  std::string config_file;
  std::vector<std::string> overrides;  // --set key.path=value on the evaluation file
  std::string out_dir;                 // --out (overrides output.dir)
  int threads = -1;                    // --threads (overrides threads); -1 = the evaluation file's
  std::string progress;                // --progress for every run; empty = each job's run.progress
  bool restart = false;                // --restart: start every variant's run over
  // The command written into eval.md / eval.json; empty = "ikeer eval <config_file>".
  std::string command;
};

struct EvalSummary {
  std::string out_dir;
  std::vector<RunSummary> runs;  // per variant, in table order
  EvalTable table;
  std::string json_path, markdown_path, report_path;
};

// Runs the evaluation. Each variant's job is opened (OpenJob) with registries of its own from
// `registries` (the built-ins), into which its plug-ins are loaded. `log` (may be null) gets one
// line per step. Throws ConfigError for configuration problems (before any run), Error for
// others.
EvalSummary RunEval(const EvalOptions& options, const RegistriesFactory& registries,
                    std::ostream* log = nullptr);

}  // namespace ikeer::curation
