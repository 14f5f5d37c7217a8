// `ikeer merge OUT`: combine the tasks of a sharded run into the global listings.
#include <filesystem>
#include <iostream>

#include "curation/html_report.h"
#include "curation/run_info.h"
#include "curation/run_layout.h"
#include "curation/run_outputs.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

cli::Action Setup(CLI::App* sub) {
  auto out = std::make_shared<std::string>();
  sub->add_option("out", *out, "output folder of a (sharded) run")->required();
  return [out]() -> int {
    const curation::RunLayout layout{fs::absolute(*out)};
    if (!curation::IsRunFolder(layout)) {
      std::cerr << "ikeer merge: " << layout.root.string() << ": no run.json (not a run folder)\n";
      return cli::kExitConfigError;
    }
    const int num_tasks = curation::ReadRunInfo(layout).num_tasks;
    curation::MergeResult r = curation::MergeRun(layout, num_tasks);
    const auto report = curation::WriteHtmlReport(layout.root);
    std::cout << "merged " << num_tasks << " task(s): kept " << r.kept << " (" << r.samples
              << " samples), dropped " << r.dropped << ", failed " << r.failed << "\n";
    if (!r.incomplete.empty()) {
      std::cout << "INCOMPLETE: task(s)";
      for (int t : r.incomplete) std::cout << " " << t;
      std::cout << " have not finished (" << r.pending
                << " sequences pending); the listings cover only what is done\n";
      return cli::kExitRuntimeError;
    }
    std::cout << "  " << (layout.root / "manifest.jsonl").string() << "\n"
              << "  " << report.string() << "\n";
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("merge", "Combine the tasks of a sharded run into global listings", Setup);
