// `ikeer status OUT`: how far a run is — counts per state and per drop reason, what is left.
#include <filesystem>
#include <iostream>
#include <map>

#include "curation/ledger.h"
#include "curation/run_info.h"
#include "curation/run_layout.h"
#include "curation/run_outputs.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;

cli::Action Setup(CLI::App* sub) {
  auto out = std::make_shared<std::string>();
  sub->add_option("out", *out, "output folder of a run")->required();
  return [out]() -> int {
    const curation::RunLayout layout{fs::absolute(*out)};
    if (!curation::IsRunFolder(layout)) {
      std::cerr << "ikeer status: " << layout.root.string() << ": no run.json (not a run folder)\n";
      return cli::kExitConfigError;
    }
    const curation::RunInfo run = curation::ReadRunInfo(layout);
    const int num_tasks = run.num_tasks;
    std::cout << "run: " << layout.root.string() << "\n"
              << "  job " << run.job_name << " (" << run.job_file << "), config "
              << run.config_hash.substr(0, 12) << ", " << num_tasks << " task(s)\n";
    int64_t totals[4] = {0, 0, 0, 0};
    std::map<std::string, int64_t> reasons;
    for (int t = 0; t < num_tasks; ++t) {
      curation::TaskStatus st = curation::ReadTaskStatus(layout, t);
      if (!st.ledger_exists) {
        std::cout << "  " << curation::TaskName(t) << ": not started\n";
        continue;
      }
      std::cout << "  " << curation::TaskName(t) << ": kept " << st.kept << ", dropped "
                << st.dropped << ", failed " << st.failed << ", pending " << st.pending
                << (st.complete() ? "  (complete)" : "") << "\n";
      totals[0] += st.pending;
      totals[1] += st.kept;
      totals[2] += st.dropped;
      totals[3] += st.failed;
      curation::LedgerOptions opts;
      opts.read_only = true;
      curation::Ledger ledger(layout.ledger(t), opts);
      for (const curation::ReasonCount& rc : ledger.CountsByReason()) {
        reasons[std::string(curation::ToString(rc.state)) + " " + rc.stage + "/" + rc.reason] +=
            rc.count;
      }
    }
    std::cout << "total: kept " << totals[1] << ", dropped " << totals[2] << ", failed "
              << totals[3] << ", pending " << totals[0] << "\n";
    if (!reasons.empty()) {
      std::cout << "by reason:\n";
      for (const auto& [r, n] : reasons) std::cout << "  " << r << ": " << n << "\n";
    }
    std::cout << (totals[0] == 0
                      ? "nothing left to do\n"
                      : std::to_string(totals[0]) + " sequence(s) left: run again to resume\n");
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("status", "Show a run's progress: counts per state and drop reason", Setup);
