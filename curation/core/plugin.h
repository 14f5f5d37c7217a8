// Plug-ins: extend a job's graph (stages) and the refinement objective (losses) from a shared
// library, without forking ikeer.
//
// A plug-in is a shared library, listed under `plugins:` in the job file, that exports one C
// function. ikeer loads it (dlopen) before validating the job, so its stages and losses can be
// named and parameterised in the same file:
//
//   // my_plugin.cc — build with: add_library(my_plugin MODULE my_plugin.cc), include ikeer's
//   // source root, compile with the same compiler and flags as ikeer (C++17, same ABI).
//   #include "curation/core/plugin.h"
//   extern "C" int ikeer_plugin_register(ikeer::curation::PluginContext* ctx) {
//     if (ctx->abi_version != IKEER_PLUGIN_ABI_VERSION) return 1;   // built for another ikeer
//     ctx->stages->Register({"my_stage", "what it does", decls, factory});
//     // ikeer_refine's losses (retarget/stages/losses/loss.h), where the job has them:
//     if (auto* losses = ctx->extensions->Find<ikeer::retarget::LossRegistry>("losses"))
//       losses->Register(...);
//     return 0;
//   }
//
// The symbols the plug-in calls (registries, Params, Sequence) resolve against the `ikeer`
// executable, which exports them. A non-zero return, a missing entry point or a library that
// fails to load is reported as an Error naming the library path and the problem.
#pragma once

#include <string>
#include <vector>

#include "curation/core/extensions.h"
#include "curation/core/stage_registry.h"

// Bumped whenever PluginContext or the interfaces it reaches change incompatibly.
#define IKEER_PLUGIN_ABI_VERSION 3

namespace ikeer::curation {

struct PluginContext {
  int abi_version = IKEER_PLUGIN_ABI_VERSION;
  StageRegistry* stages = nullptr;
  Extensions* extensions = nullptr;  // the job's extension points (never null from the engine)
};

// Name of the function a plug-in must export.
inline constexpr const char* kPluginEntryPoint = "ikeer_plugin_register";

// Loads each library (paths relative to `base_dir` unless absolute) and calls its entry point.
// Libraries stay loaded for the life of the process. Error names the path and what failed.
void LoadPlugins(const std::vector<std::string>& paths, const std::string& base_dir,
                 PluginContext* context);

}  // namespace ikeer::curation

extern "C" {
// The signature a plug-in exports.
typedef int (*IkeerPluginRegisterFn)(ikeer::curation::PluginContext* context);
}
