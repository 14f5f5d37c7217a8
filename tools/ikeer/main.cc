// The `ikeer` command line: one executable, one subcommand per task (see `ikeer --help`).
#include <malloc.h>

#include <algorithm>
#include <iostream>
#include <map>

#include "io/error.h"
#include "tools/ikeer/command.h"

namespace ikeer::cli {
std::vector<CommandInfo>& Commands() {
  static std::vector<CommandInfo> commands;
  return commands;
}
}  // namespace ikeer::cli

int main(int argc, char** argv) {
  using namespace ikeer::cli;
  // Keep freed memory in the heap instead of handing it back to the kernel: the refinement's
  // solver allocates and frees tens of MB per Ceres iteration (Jacobians, normal equations), and
  // with glibc's defaults every allocation is a fresh mmap whose pages fault in again (20 % of
  // the refinement's time; 213k page faults -> 16k on the demo job). Peak memory is unchanged; it
  // is only not returned between uses.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"ikeer: curate robot-native co-speech motion datasets (IK-EER)", "ikeer"};
  app.set_version_flag("--version", std::string(IKEER_VERSION));
  app.require_subcommand(1);
  app.fallthrough(false);

  // Registration order depends on link order; list subcommands alphabetically instead.
  std::vector<CommandInfo> commands = Commands();
  std::sort(commands.begin(), commands.end(),
            [](const CommandInfo& a, const CommandInfo& b) { return a.name < b.name; });
  std::map<CLI::App*, Action> actions;
  for (const CommandInfo& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    actions[sub] = c.setup(sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : kExitConfigError;
  }
  for (auto& [sub, action] : actions) {
    if (!sub->parsed()) continue;
    try {
      return action();
    } catch (const ikeer::Error& e) {
      std::cerr << "ikeer " << sub->get_name() << ": error: " << e.what() << "\n";
      return kExitRuntimeError;
    } catch (const std::exception& e) {
      std::cerr << "ikeer " << sub->get_name() << ": unexpected error: " << e.what() << "\n";
      return kExitRuntimeError;
    }
  }
  return kExitConfigError;
}
