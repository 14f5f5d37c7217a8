// `ikeer submit CONFIG --tasks N`: run a job on a Slurm cluster as an array of N tasks plus a
// merge job (see curation/slurm_submit.h).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/job_config.h"
#include "curation/run_info.h"
#include "curation/run_layout.h"
#include "curation/runner.h"
#include "curation/slurm_submit.h"
#include "retarget/robot_description.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

struct Args {
  std::string config;
  int tasks = 0;
  std::string out;
  std::string partition;
  std::string time;
  int cpus_per_task = 0;  // 0: run.threads of the job when set, else 1
  std::vector<std::string> overrides;
  bool dry_run = false;
};

// A folder that already holds a run must be resumed with the same settings, or every task
// would refuse to start; say so now rather than in N task logs.
void CheckResumable(const curation::RunLayout& layout, const std::string& config_hash, int tasks) {
  if (!curation::IsRunFolder(layout)) return;
  curation::RunInfo run;
  try {
    run = curation::ReadRunInfo(layout);
  } catch (const Error& e) {
    throw curation::ConfigError({{"", 0, "", e.what()}});  // the message names run.json
  }
  if (run.num_tasks != tasks) {
    throw curation::ConfigError(
        {{layout.run_json().string(), 0, "--tasks",
          "this output folder holds a run of " + std::to_string(run.num_tasks) +
              " task(s); resume it with --tasks " + std::to_string(run.num_tasks) +
              ", or choose another --out"}});
  }
  if (run.config_hash != config_hash) {
    throw curation::ConfigError(
        {{layout.run_json().string(), 0, "",
          "this output folder holds a run with different settings (config hash " +
              run.config_hash.substr(0, 12) + ", now " + config_hash.substr(0, 12) +
              "); choose another --out (`ikeer run` explains what changed)"}});
  }
}

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("config", args->config, "job file (YAML)")->required();
  sub->add_option("--tasks,-n", args->tasks, "number of array tasks (shards of the corpus)")
      ->required()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--out,-o", args->out, "output folder (overrides output.dir)");
  sub->add_option("--partition,-p", args->partition, "Slurm partition (default: the cluster's)");
  sub->add_option("--time,-t", args->time,
                  "time limit per task, Slurm syntax, e.g. 4:00:00 (default: the partition's)");
  sub->add_option("--cpus-per-task,-c", args->cpus_per_task,
                  "CPUs per task, also its --threads (default: run.threads if set, else 1)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--set", args->overrides,
                  "override a config key for every task (repeatable; validated like the file)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  sub->add_flag("--dry-run", args->dry_run,
                "print the scripts and the sbatch commands; write and submit nothing");
  return [args]() -> int {
    curation::SlurmJobSpec spec;
    try {
      // Opening the job checks everything a task would (robot, retarget, corpus): better found
      // now than in the log of every task after a wait in the queue.
      const curation::OpenedJob opened = curation::OpenJob(
          curation::BuiltinRegistries(), {args->config, args->overrides, args->out});
      const curation::JobConfig& job = opened.config;
      spec.out_dir = opened.out_dir;
      if (spec.out_dir.empty()) {
        throw curation::ConfigError(
            {{job.file, 0, "output.dir", "no output folder: set output.dir or --out"}});
      }
      CheckResumable(curation::RunLayout{spec.out_dir}, job.Hash(), args->tasks);
      spec.ikeer_binary = fs::read_symlink("/proc/self/exe").string();
      spec.config_file = job.file;
      spec.overrides = args->overrides;
      spec.work_dir = fs::current_path().string();
      spec.job_name = job.name;
      spec.tasks = args->tasks;
      spec.cpus_per_task = args->cpus_per_task > 0 ? args->cpus_per_task
                           : job.run.threads > 0   ? static_cast<int>(job.run.threads)
                                                   : 1;
      spec.partition = args->partition;
      spec.time = args->time;
      curation::CheckSlurmJobSpec(spec);
    } catch (const curation::ConfigError& e) {
      std::cerr << "ikeer submit: " << e.what() << "\n";
      return cli::kExitConfigError;
    } catch (const Error& e) {
      std::cerr << "ikeer submit: " << e.what() << "\n";
      return cli::kExitConfigError;
    }

    if (args->dry_run) {
      std::cout << "# " << curation::ArrayScriptPath(spec).string() << "\n"
                << curation::ArrayScript(spec) << "\n"
                << "# " << curation::MergeScriptPath(spec).string() << "\n"
                << curation::MergeScript(spec) << "\n"
                << "# dry run: would submit\n"
                << curation::ShellCommandLine(curation::ArraySubmitCommand(spec, "sbatch")) << "\n"
                << curation::ShellCommandLine(
                       curation::MergeSubmitCommand(spec, "sbatch", "ARRAY_JOB_ID"))
                << "\n";
      return cli::kExitOk;
    }

    const std::string sbatch = curation::FindOnPath("sbatch");
    if (sbatch.empty()) {
      std::cerr << "ikeer submit: sbatch not found on PATH: run this on a Slurm login node "
                   "(or see tools/install-deps --slurm); nothing was written or submitted\n";
      return cli::kExitRuntimeError;
    }
    const curation::SlurmSubmission s = curation::SubmitToSlurm(spec, sbatch);
    std::cout << "array job " << s.array_job_id << ": " << spec.tasks << " task(s) of "
              << spec.cpus_per_task << " CPU(s) (" << curation::ArrayScriptPath(spec).string()
              << ")\n"
              << "merge job " << s.merge_job_id << ": after the array (afterany:" << s.array_job_id
              << ") (" << curation::MergeScriptPath(spec).string() << ")\n"
              << "  logs:   " << (fs::path(spec.out_dir) / "logs").string() << "/slurm-"
              << s.array_job_id << "_*.out, slurm-merge-" << s.merge_job_id << ".out\n"
              << "  status: ikeer status " << curation::ShellQuote(spec.out_dir) << "\n"
              << "  submit again with the same arguments to resume unfinished tasks\n";
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("submit", "Run a job on a Slurm cluster: an array of tasks, then a merge", Setup);
