#include "curation/eval/eval_runner.h"

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "curation/core/diagnostics.h"
#include "curation/eval/eval_config.h"
#include "curation/eval/eval_outputs.h"
#include "curation/html_report.h"
#include "curation/job_config.h"
#include "curation/open_job.h"
#include "curation/run_info.h"
#include "curation/run_layout.h"
#include "curation/runner.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/json_file.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The command line that reproduces the table, overrides included.
std::string EvalCommand(const EvalOptions& o) {
  std::string c = "ikeer eval " + o.config_file;
  for (const std::string& s : o.overrides) c += " --set " + s;
  return c;
}

constexpr char kMetricsStage[] = "retarget_metrics";

// A variant whose job file loaded and checked, ready to run.
struct PreparedVariant {
  EvalVariantConfig config;
  JobConfig job;
  std::shared_ptr<const retarget::RobotDescription> robot;
  std::shared_ptr<const OpenedJob> opened;           // its robot, retarget section, corpus, stages
  std::string metrics_stage;                         // id of its (last) retarget_metrics stage
  std::shared_ptr<const retarget::KeypointMap> map;  // the job's retarget: keypoint map
  fs::path run_dir;
};

std::string Where(size_t i) { return "variants[" + std::to_string(i) + "]"; }

// Settings of an earlier run in `run_dir` that RunJob would refuse to resume (checked here so
// the refusal comes before any variant runs). Empty when it may resume.
std::string ResumeConflict(const fs::path& run_dir, const JobConfig& job) {
  const RunLayout layout{run_dir};
  if (!IsRunFolder(layout)) return "";
  RunInfo old;
  try {
    old = ReadRunInfo(layout);
  } catch (const Error& e) {
    return std::string(e.what()) + "; use --restart";
  }
  if (old.config_hash != job.Hash()) {
    return run_dir.string() + " holds a run of this variant with other settings (config hash " +
           old.config_hash.substr(0, 12) + ", now " + job.Hash().substr(0, 12) +
           "); use --restart to start it over, or another --out";
  }
  return "";
}

// fps of a complete run from its stats.json: frames ÷ stage seconds summed over workers (0 when
// stats.json is missing or lacks them).
double StatsFps(const fs::path& run_dir) {
  const fs::path path = run_dir / "stats.json";
  if (!fs::exists(path)) return 0.0;
  const json stats = io::ReadJsonFile(path);
  if (!stats.contains("frames") || !stats.contains("stages")) return 0.0;
  double seconds = 0.0;
  for (const json& s : stats["stages"]) seconds += s.value("seconds", 0.0);
  const double frames = stats["frames"].value("in", 0.0);
  return seconds > 0.0 ? frames / seconds : 0.0;
}

const StageConfig* FindStage(const JobConfig& job, const std::string& stage) {
  const StageConfig* found = nullptr;
  for (const StageConfig& s : job.stages) {
    if (s.stage == stage) found = &s;
  }
  return found;
}

// The `load` and `human_fk` stages of `job` (its parameters, or the defaults when the job has
// no such stage), as a HumanLoader.
HumanLoader MakeHumanLoader(const JobConfig& job, const StageRegistry& registry,
                            const JobResources& resources) {
  std::vector<std::pair<std::string, std::shared_ptr<Stage>>> stages;
  for (const char* name : {"load", "human_fk"}) {
    const StageInfo* info = registry.Find(name);
    if (info == nullptr) throw Error(std::string("eval: no stage '") + name + "' registered");
    const StageConfig* sc = FindStage(job, name);
    const Params params = sc != nullptr ? sc->params : DefaultParams(info->params);
    stages.emplace_back(name, std::shared_ptr<Stage>(info->create(params, resources)));
  }
  return [stages](const io::SequenceRef& ref) {
    Sequence seq;
    seq.ref = ref;
    for (const auto& [name, stage] : stages) {
      const StageResult r = stage->Process(seq);
      if (r.decision != Decision::kKeep) {
        throw Error("eval: stage " + name + " did not keep sequence " + ref.id + " (" + r.reason +
                    ": " + r.details + ")");
      }
    }
    return seq;
  };
}

}  // namespace

EvalSummary RunEval(const EvalOptions& options, const RegistriesFactory& registries,
                    std::ostream* log) {
  const EvalConfig config = LoadEvalConfig(options.config_file, options.overrides);
  Diagnostics d(config.file);
  std::vector<Diagnostic> job_problems;  // from the variants' own files

  // ---- check everything before any run ---------------------------------------------------
  const std::string out = options.out_dir.empty()
                              ? config.out_dir
                              : fs::absolute(options.out_dir).lexically_normal().string();
  if (out.empty()) d.Add(0, "output.dir", "no output folder: set output.dir or --out");
  const std::vector<std::string> overrides = CorpusOverrides(config.corpus);
  std::vector<PreparedVariant> variants;
  for (size_t i = 0; i < config.variants.size(); ++i) {
    PreparedVariant v;
    v.config = config.variants[i];
    v.run_dir = fs::path(out) / "variants" / v.config.label;
    try {
      v.opened = std::make_shared<OpenedJob>(
          OpenJob(registries(), {v.config.job_file, overrides, v.run_dir.string()}));
      v.job = v.opened->config;
    } catch (const ConfigError& e) {
      job_problems.insert(job_problems.end(), e.diagnostics().begin(), e.diagnostics().end());
      continue;
    }
    const std::string what = "job " + v.config.job_file;
    if (const StageConfig* m = FindStage(v.job, kMetricsStage)) {
      v.metrics_stage = m->id;
    } else {
      d.Add(v.config.line, Where(i),
            what + " has no retarget_metrics stage (the table is made of its metrics)");
    }
    if (v.job.robot.empty()) d.Add(v.config.line, Where(i), what + " has no robot");
    v.robot = v.opened->resources.robot;
    // The job's keypoint map (its retarget: section), which its retarget_metrics stage uses.
    if (v.opened->resources.retarget) {
      v.map = std::shared_ptr<const retarget::KeypointMap>(v.opened->resources.retarget,
                                                           &v.opened->resources.retarget->map);
    }
    if (!out.empty() && !options.restart) {
      const std::string conflict = ResumeConflict(v.run_dir, v.job);
      if (!conflict.empty()) d.Add(v.config.line, Where(i), conflict);
    }
    variants.push_back(std::move(v));
  }
  HumanLoader load_human;
  if (job_problems.empty() && d.empty()) {
    const OpenedJob& first = *variants.front().opened;  // the human side: the first variant's
    try {
      load_human = MakeHumanLoader(first.config, first.stages, first.resources);
    } catch (const Error& e) {
      d.Add(variants.front().config.line, Where(0), e.what());
    }
  }
  if (!job_problems.empty() || !d.empty()) {
    std::vector<Diagnostic> all = d.items();
    all.insert(all.end(), job_problems.begin(), job_problems.end());
    throw ConfigError(all);
  }

  // ---- run the variants ------------------------------------------------------------------
  EvalSummary summary;
  summary.out_dir = out;
  fs::create_directories(out);
  const int threads = options.threads >= 0 ? options.threads : static_cast<int>(config.threads);
  EvalTableInputs inputs;
  inputs.corpus_root = config.corpus.path;
  inputs.corpus = variants.front().opened->corpus;
  inputs.load_human = load_human;
  inputs.align_mode = config.align_mode;
  std::vector<std::pair<double, std::string>> speeds;
  for (const PreparedVariant& v : variants) {
    RunOptions run;
    run.config_file = v.config.job_file;
    run.overrides = overrides;
    run.out_dir = v.run_dir.string();
    run.threads = threads;
    run.progress = options.progress;
    run.restart = options.restart;
    const RunSummary s = RunJob(run, registries());
    if (s.pending > 0 || !s.merged) {
      throw Error("eval: the run of variant " + v.config.label + " in " + s.out_dir +
                  " did not finish (" + std::to_string(s.pending) + " pending)");
    }
    WriteHtmlReport(v.run_dir);
    const bool timed = s.processed > 0 && s.seconds > 0.0;
    speeds.emplace_back(timed ? static_cast<double>(s.frames) / s.seconds : StatsFps(v.run_dir),
                        timed ? "run" : "stats");
    if (log != nullptr) {
      *log << "variant " << v.config.label << ": " << s.selected << " sequences (" << s.already_done
           << " done before, " << s.processed << " now, " << s.frames << " frames in " << s.seconds
           << " s); kept " << s.kept << ", dropped " << s.dropped << ", failed " << s.failed
           << "\n";
    }
    summary.runs.push_back(s);
    inputs.variants.push_back({v.config.label, v.run_dir, v.metrics_stage, v.robot, v.map});
  }

  // ---- the table and its files -----------------------------------------------------------
  summary.table = ComputeEvalTable(inputs);
  for (size_t i = 0; i < summary.table.rows.size(); ++i) {
    summary.table.rows[i].fps = speeds[i].first;
    summary.table.rows[i].fps_source = speeds[i].second;
  }
  EvalDescription description;
  description.name = config.name;
  description.command = options.command.empty() ? EvalCommand(options) : options.command;
  description.corpus = config.corpus.path;
  description.threads = threads;
  for (const PreparedVariant& v : variants) {
    description.job_files.push_back(
        fs::path(v.config.job_file).lexically_relative(config.base_dir).string());
  }
  const RunLayout layout{out};
  summary.json_path = (layout.root / "eval.json").string();
  summary.markdown_path = (layout.root / "eval.md").string();
  io::WriteFileAtomically(summary.json_path, EvalJson(summary.table, description).dump(2) + "\n");
  io::WriteFileAtomically(summary.markdown_path, EvalMarkdown(summary.table, description));
  ReportOptions report;
  report.output = layout.root / "report.html";
  report.extra_sections.push_back(
      {"eval", "Evaluation", EvalHtmlSection(summary.table, description)});
  summary.report_path = WriteHtmlReport(variants.front().run_dir, report).string();
  return summary;
}

}  // namespace ikeer::curation
