// An evaluation file (YAML) for `ikeer eval`: which retargeting variants (job files) to run on
// one shared corpus, and where the comparison table goes.
//
// Loading is as strict as a job file's (job_config.h): unknown keys, wrong types, missing or
// duplicate variants are reported with file, line and key (ConfigError) before any work starts.
// Relative paths resolve against the evaluation file's folder.
//
//   name: demo_eval                  # optional; default: the file's stem
//   corpus:                          # required; the same keys as a job's corpus (format, path,
//     path: ../demo_out/corpus       #   splits, speakers, ids, exclude_ids, limit, fps, and a
//                                    #   bvh corpus's keys). It replaces every variant job's
//                                    #   corpus section.
//   variants:                        # required, non-empty: job files, each a path or a mapping
//     - variants/ik_only.yaml        #   with `job:` and an optional `label:` (default: the job
//     - {job: variants/ikeer.yaml, label: full}  # file's stem); labels are folder names
//   output:
//     dir: ../demo_out/eval          # required unless --out is given
//   threads: 0                       # worker threads of each run (0 = all cores)
//   align_mode: paper                # Align/BC mode (retarget/metrics/align_bc.h): paper|corrected
//
// Only the file itself is read here; the variant job files are checked by the evaluation
// (eval_runner.h), which loads each of them before running any.
#pragma once

#include <string>
#include <vector>

#include "curation/job_config.h"
#include "retarget/metrics/align_bc.h"

namespace ikeer::curation {

struct EvalVariantConfig {
  std::string label;     // [A-Za-z0-9_.-]+, unique; the run goes to OUT/variants/<label>/
  std::string job_file;  // absolute path of the variant's job file
  int line = 0;          // where the entry was written (for messages)
};

struct EvalConfig {
  std::string file;      // absolute path of the evaluation file
  std::string base_dir;  // its folder
  std::string name;
  CorpusConfig corpus;  // path absolute
  std::vector<EvalVariantConfig> variants;
  std::string out_dir;  // absolute, or empty when the file has none (then --out is required)
  int64_t threads = 0;  // 0 = all cores
  retarget::BeatMode align_mode = retarget::BeatMode::kPaper;
};

// Parses and checks `file` with `--set key.path=value` overrides applied first (as a job file's:
// relative paths given with --set resolve against the working directory). Throws ConfigError
// listing every problem.
EvalConfig LoadEvalConfig(const std::string& file, const std::vector<std::string>& overrides = {});

// The `--set` overrides that replace a job's corpus section with `corpus` (every key of
// CorpusDecls, so nothing of the job's own selection survives).
std::vector<std::string> CorpusOverrides(const CorpusConfig& corpus);

}  // namespace ikeer::curation
