// `ikeer eval CONFIG`: run the retargeting variants of an evaluation file on one corpus and
// write the comparison table (curation/eval/eval_runner.h).
#include <iostream>
#include <memory>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/eval/eval_runner.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;

cli::Action Setup(CLI::App* sub) {
  auto options = std::make_shared<curation::EvalOptions>();
  sub->add_option("config", options->config_file, "evaluation file (YAML)")->required();
  sub->add_option("--set", options->overrides,
                  "override a key of the evaluation file, e.g. --set corpus.path=/data/cmu "
                  "(repeatable; validated like the file)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  sub->add_option("--out,-o", options->out_dir, "output folder (overrides output.dir)");
  sub->add_option("--threads,-j", options->threads,
                  "worker threads of each run (0 = all cores; overrides threads)");
  sub->add_option("--progress", options->progress, "auto | bar | log | none (every run)");
  sub->add_flag("--restart", options->restart,
                "discard the variants' earlier runs in the output folder and start over");
  return [options]() -> int {
    curation::EvalSummary s;
    try {
      s = curation::RunEval(*options, curation::BuiltinRegistries, &std::cout);
    } catch (const curation::ConfigError& e) {
      std::cerr << "ikeer eval: " << e.what() << "\n";
      return cli::kExitConfigError;
    }
    const curation::EvalTable& t = s.table;
    std::cout << t.ids.size() << " sequences kept by every variant (" << t.frames
              << " frames) scored; " << t.not_kept_by_all << " kept by some variants only, "
              << t.different_pieces << " cut differently\n";
    for (const curation::EvalRow& row : t.rows) {
      std::cout << "  " << row.label << ": G_MPJPE " << row.g_mpjpe << " m, Align " << row.align
                << ", NCC " << row.ncc << ", " << row.fps << " frames/s (" << row.fps_source
                << ")\n";
    }
    std::cout << "  human source: Align " << t.human.align << "\n"
              << "output: " << s.out_dir << "\n"
              << "  table:  " << s.markdown_path << "\n"
              << "  json:   " << s.json_path << "\n"
              << "  report: " << s.report_path << "\n";
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("eval", "Run retargeting variants on one corpus and write the comparison table",
              Setup);
