// `ikeer make-demo-corpus --out DIR`: write the synthetic BEAT2-layout demo corpus
// (tools/ikeer/demo_corpus.h) — clean talking sequences plus a known fraction of defective
// ones, with the truth in DIR/defects.json.
#include <iostream>
#include <memory>

#include "io/error.h"
#include "tools/ikeer/command.h"
#include "tools/ikeer/demo_corpus.h"

namespace {

using namespace ikeer;

cli::Action Setup(CLI::App* sub) {
  auto options = std::make_shared<demo::DemoCorpusOptions>();
  sub->add_option("--out,-o", options->out_dir, "output folder (BEAT2 layout)")->required();
  sub->add_option("--sequences,-n", options->sequences, "number of sequences")
      ->capture_default_str();
  sub->add_option("--seconds", options->seconds, "motion length of each sequence (s, 6–600)")
      ->capture_default_str();
  sub->add_option("--seed", options->seed, "random seed (same seed -> byte-identical corpus)")
      ->capture_default_str();
  sub->add_option("--defect-fraction", options->defect_fraction,
                  "fraction of sequences that get one deliberate defect (0–1)")
      ->capture_default_str();
  sub->add_flag("--force", options->force,
                "replace an earlier demo corpus in --out (removes only the generator's outputs)");
  return [options]() -> int {
    try {
      demo::ValidateDemoCorpusOptions(*options);
    } catch (const Error& e) {
      std::cerr << "ikeer " << e.what() << "\n";
      return cli::kExitConfigError;
    }
    const demo::DemoCorpusSummary summary = demo::MakeDemoCorpus(*options);
    std::cout << demo::FormatDemoCorpusSummary(summary);
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND(
    "make-demo-corpus",
    "Write a small synthetic BEAT2-layout corpus with known defects (for demos and tests)", Setup);
