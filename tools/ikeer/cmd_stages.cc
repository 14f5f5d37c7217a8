// `ikeer stages [CONFIG]`: every registered stage and refinement loss with its declared
// parameters (with a job file, its plug-ins' stages and losses too).
#include <iostream>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/runner.h"
#include "retarget/stages/losses/loss_registry.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;

cli::Action Setup(CLI::App* sub) {
  auto config = std::make_shared<std::string>();
  sub->add_option("config", *config, "job file whose plug-ins to load as well");
  return [config]() -> int {
    curation::JobRegistries registries = curation::BuiltinRegistries();
    const curation::StageRegistry& registry = registries.stages;
    const retarget::LossRegistry& losses =
        *registries.extensions->Find<retarget::LossRegistry>(retarget::kLossesExtension);
    if (!config->empty()) {
      try {
        curation::LoadJobPlugins(*config, {}, &registries);
      } catch (const curation::ConfigError& e) {
        std::cerr << "ikeer stages: " << e.what() << "\n";
        return cli::kExitConfigError;
      }
    }
    auto print_params = [](const curation::ParamDecls& decls) {
      for (const curation::ParamSpec& p : decls.specs()) {
        std::cout << "  " << p.name << " (" << curation::ParamTypeName(p.type) << ", default "
                  << curation::FormatParamValue(p.default_value);
        const std::string range = curation::FormatParamRange(p);
        if (!range.empty()) std::cout << ", " << range;
        std::cout << "): " << p.doc << "\n";
      }
    };
    for (const curation::StageInfo* info : registry.All()) {
      std::cout << info->name << ": " << info->doc << "\n";
      if (!info->default_needs.empty()) {
        std::cout << "  needs:";
        for (const auto& n : info->default_needs) std::cout << " " << n;
        std::cout << "\n";
      }
      if (!info->needs_products.empty() || !info->makes_products.empty()) {
        std::cout << "  products:";
        for (const auto& n : info->needs_products) std::cout << " <" << n;
        for (const auto& n : info->makes_products) std::cout << " >" << n;
        std::cout << "  (< reads, > makes)\n";
      }
      print_params(info->params);
      std::cout << "\n";
    }
    // The losses ikeer_refine's `losses:` entries can name.
    std::cout << "losses (for ikeer_refine):\n\n";
    for (const retarget::LossInfo* info : losses.All()) {
      std::cout << "loss " << info->name << ": " << info->doc << "\n";
      print_params(info->params);
      std::cout << "\n";
    }
    return cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("stages", "List every stage and its declared parameters", Setup);
