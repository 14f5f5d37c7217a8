// `ikeer report OUT`: write the run's self-contained HTML report (curation/html_report.h).
#include <filesystem>
#include <iostream>
#include <memory>

#include "curation/html_report.h"
#include "curation/run_info.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

struct Args {
  std::string out;
  std::string output;
  int max_examples = 10;
};

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("out", args->out, "output folder of a run (after `ikeer merge`)")->required();
  sub->add_option("--output,-o", args->output, "page to write (default: OUT/report.html)");
  sub->add_option("--max-examples", args->max_examples,
                  "example sequences listed per drop/fail reason")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return [args]() -> int {
    const fs::path out = args->out;
    if (!curation::IsRunFolder(curation::RunLayout{out})) {
      std::cerr << "ikeer report: " << fs::absolute(out).string()
                << ": no run.json (not a run folder)\n";
      return cli::kExitConfigError;
    }
    curation::ReportOptions options;
    options.output = args->output;
    options.max_examples = args->max_examples;
    // Errors (malformed listings, named file:line) reach main(), which prints them.
    std::cout << curation::WriteHtmlReport(out, options).string() << "\n";
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("report", "Write a run's self-contained HTML report (OUT/report.html)", Setup);
