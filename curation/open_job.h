// One way to open a job: every command that runs or inspects a job (run, eval, workspace,
// bench, submit) starts here, so none of them can drift from the others.
//
// OpenJob loads, in order and all before any sequence is touched: the job's plug-ins (into
// the stage registry and the extension points, e.g. ikeer_refine's losses), the validated
// job file, the robot description (and its hash), the human body model, the `retarget:`
// section (the keypoint map against the robot), and the corpus through the registry of
// `corpus.format`. Every problem is a ConfigError naming the file and key.
//
//   curation::OpenedJob job = curation::OpenJob(BuiltinRegistries(), {"configs/demo.yaml"});
//   for (const io::SequenceRef& r : job.SelectSequences()) ...
//   auto stage = job.stages.Find("ik_init")->create(params, job.resources);
//
// The registries come from the caller because the engine never names a concrete stage:
// the wiring (curation/builtins/builtin_stages.h) fills them with the built-ins.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "curation/core/extensions.h"
#include "curation/core/job_resources.h"
#include "curation/core/stage_registry.h"
#include "curation/job_config.h"
#include "io/corpus.h"

namespace ikeer::curation {

// What a job may be built from: its stages, the components' extension points, the corpus
// formats. Plug-ins add to the first two when the job is opened.
struct JobRegistries {
  StageRegistry stages;
  std::shared_ptr<Extensions> extensions = std::make_shared<Extensions>();
  const io::CorpusRegistry* corpora = &io::BuiltinCorpora();
};

// Makes a fresh set of registries (each job gets its own: plug-ins register into them).
using RegistriesFactory = std::function<JobRegistries()>;

struct OpenJobOptions {
  std::string config_file;
  std::vector<std::string> overrides;  // --set key.path=value
  // The output folder (--out; default output.dir); it decides the resources' output and cache
  // folders. Empty and no output.dir: the job still opens, with no output folder.
  std::string out_dir;
  bool open_corpus = true;  // false: skip listing the corpus (e.g. `ikeer stages JOB`)
};

struct OpenedJob {
  JobConfig config;
  StageRegistry stages;  // the registry the job was validated against (with plug-ins)
  JobResources resources;
  std::string out_dir;  // absolute; empty when neither --out nor output.dir says
  std::shared_ptr<const io::Corpus> corpus;  // = resources.corpus

  // The corpus's sequences that `corpus:` selects, in id order (no --shard applied).
  std::vector<io::SequenceRef> SelectSequences() const;
};

// Loads only the `plugins:` of a job file into the registries (before its validation).
void LoadJobPlugins(const std::string& config_file, const std::vector<std::string>& overrides,
                    JobRegistries* registries);

// Throws ConfigError for every problem of the job (nothing has been written anywhere).
OpenedJob OpenJob(JobRegistries registries, const OpenJobOptions& options);

}  // namespace ikeer::curation
