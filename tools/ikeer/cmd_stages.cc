// `ikeer stages [CONFIG]`: every registered stage with its declared parameters (with a job
// file, its plug-ins' stages too).
#include <iostream>

#include "curation/core/diagnostics.h"
#include "curation/runner.h"
#include "curation/stages/builtin_stages.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;

cli::Action Setup(CLI::App* sub) {
  auto config = std::make_shared<std::string>();
  sub->add_option("config", *config, "job file whose plug-ins to load as well");
  return [config]() -> int {
    curation::StageRegistry registry;
    curation::RegisterBuiltinStages(&registry);
    if (!config->empty()) {
      try {
        curation::LoadJobPlugins(*config, {}, &registry);
      } catch (const curation::ConfigError& e) {
        std::cerr << "ikeer stages: " << e.what() << "\n";
        return cli::kExitConfigError;
      }
    }
    for (const curation::StageInfo* info : registry.All()) {
      std::cout << info->name << ": " << info->doc << "\n";
      if (!info->default_needs.empty()) {
        std::cout << "  needs:";
        for (const auto& n : info->default_needs) std::cout << " " << n;
        std::cout << "\n";
      }
      for (const curation::ParamSpec& p : info->params.specs()) {
        std::cout << "  " << p.name << " (" << curation::ParamTypeName(p.type)
                  << ", default " << curation::FormatParamValue(p.default_value);
        const std::string range = curation::FormatParamRange(p);
        if (!range.empty()) std::cout << ", " << range;
        std::cout << "): " << p.doc << "\n";
      }
      std::cout << "\n";
    }
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("stages", "List every stage and its declared parameters", Setup);
