// How a subcommand of the `ikeer` executable plugs itself in.
//
// Each subcommand lives in its own file tools/ikeer/cmd_<name>.cc and registers a setup
// function with IKEER_COMMAND; main() builds the CLI11 app from all of them, so adding a
// subcommand never touches main.cc. The setup function adds its options to `sub` and returns
// the action to run when the subcommand is chosen; the action returns the process exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace ikeer::cli {

// Process exit codes shared by all subcommands (documented in the README).
enum ExitCode : int {
  kExitOk = 0,               // everything done; every sequence kept or dropped
  kExitSequencesFailed = 3,  // the run finished but some sequences failed (see rejected.jsonl)
  kExitConfigError = 2,      // bad config / arguments; nothing was processed
  kExitRuntimeError = 1,     // an unexpected error stopped the command
};

using Action = std::function<int()>;
using Setup = std::function<Action(CLI::App* sub)>;

struct CommandInfo {
  std::string name;
  std::string description;
  Setup setup;
};

std::vector<CommandInfo>& Commands();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string description, Setup setup) {
    Commands().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

}  // namespace ikeer::cli

#define IKEER_COMMAND_CONCAT2(a, b) a##b
#define IKEER_COMMAND_CONCAT(a, b) IKEER_COMMAND_CONCAT2(a, b)
#define IKEER_COMMAND(name, description, setup)                                         \
  static ::ikeer::cli::CommandRegistrar IKEER_COMMAND_CONCAT(ikeer_command_, __LINE__)( \
      name, description, setup)
