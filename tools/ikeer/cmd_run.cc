// `ikeer run CONFIG`: curate a corpus with a job file (see curation/runner.h).
#include <cstdlib>
#include <iostream>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/html_report.h"
#include "curation/runner.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;

struct Args {
  curation::RunOptions options;
  std::string shard;
};

bool ParseShard(const std::string& text, int* task, int* count) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  try {
    size_t a = 0, b = 0;
    *task = std::stoi(text.substr(0, slash), &a);
    *count = std::stoi(text.substr(slash + 1), &b);
    return a == slash && b == text.size() - slash - 1;
  } catch (...) {
    return false;
  }
}

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("config", args->options.config_file, "job file (YAML)")->required();
  sub->add_option("--out,-o", args->options.out_dir, "output folder (overrides output.dir)");
  sub->add_option("--threads,-j", args->options.threads, "worker threads (0 = all cores)");
  sub->add_option("--shard", args->shard,
                  "process only task I of N: sequences with sha256(id) mod N == I "
                  "(default: SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT when set)");
  sub->add_option("--set", args->options.overrides,
                  "override a config key, e.g. --set corpus.path=/data/beat_english_v2.0.0 "
                  "(repeatable; validated like the file)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);  // one value per --set, so the job file may follow
  sub->add_flag("--restart", args->options.restart,
                "discard this task's earlier outputs in the folder and start over");
  sub->add_flag("--retry-failed", args->options.retry_failed,
                "process sequences that failed in an earlier run again");
  sub->add_option("--progress", args->options.progress, "auto | bar | log | none");
  sub->add_option("--stop-after", args->options.stop_after,
                  "testing aid: stop as if killed after N committed sequences")
      ->group("");
  return [args]() -> int {
    curation::RunOptions opts = args->options;
    if (!args->shard.empty()) {
      if (!ParseShard(args->shard, &opts.task, &opts.num_tasks)) {
        std::cerr << "ikeer run: --shard: expected I/N, got '" << args->shard << "'\n";
        return cli::kExitConfigError;
      }
    } else if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID")) {
      const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
      if (count == nullptr) {
        std::cerr << "ikeer run: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not\n";
        return cli::kExitConfigError;
      }
      opts.task = std::atoi(id);
      opts.num_tasks = std::atoi(count);
    }
    curation::RunSummary s;
    try {
      s = curation::RunJob(opts, curation::BuiltinRegistries());
    } catch (const curation::ConfigError& e) {
      std::cerr << "ikeer run: " << e.what() << "\n";
      return cli::kExitConfigError;
    }
    std::cout << "task " << s.task << "/" << s.num_tasks << ": " << s.selected << " sequences ("
              << s.already_done << " done before, " << s.processed << " now, " << s.frames
              << " frames in " << s.seconds << " s)\n"
              << "  kept " << s.kept << ", dropped " << s.dropped << ", failed " << s.failed
              << ", pending " << s.pending << "\n"
              << "output: " << s.out_dir << "\n";
    if (s.merged) {
      const auto report = curation::WriteHtmlReport(s.out_dir);
      std::cout << "  shards:   " << s.out_dir << "/shards/\n"
                << "  manifest: " << s.out_dir << "/manifest.jsonl\n"
                << "  rejected: " << s.out_dir << "/rejected.jsonl\n"
                << "  stats:    " << s.out_dir << "/stats.json\n"
                << "  reports:  " << s.out_dir << "/reports/\n"
                << "  report:   " << report.string() << "\n";
    } else if (s.num_tasks > 1) {
      std::cout << "  (task outputs in " << s.out_dir << "/tasks/; run `ikeer merge " << s.out_dir
                << "` when all tasks are done)\n";
    }
    if (s.pending > 0) return cli::kExitRuntimeError;
    return s.failed > 0 ? cli::kExitSequencesFailed : cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("run", "Curate a corpus with a job file (parallel, resumable)", Setup);
