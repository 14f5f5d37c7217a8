#include "curation/core/plugin.h"

#include <dlfcn.h>

#include <filesystem>

#include "io/error.h"

namespace ikeer::curation {

void LoadPlugins(const std::vector<std::string>& paths, const std::string& base_dir,
                 PluginContext* context) {
  for (const std::string& raw : paths) {
    std::filesystem::path path(raw);
    if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
    const std::string p = path.lexically_normal().string();
    if (!std::filesystem::exists(path)) throw Error("plugin " + p + ": file not found");
    // RTLD_NOW: report missing symbols here, not in the middle of a run.
    void* handle = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = ::dlerror();
      throw Error("plugin " + p + ": cannot load: " + (why ? why : "unknown dlopen error"));
    }
    ::dlerror();
    void* symbol = ::dlsym(handle, kPluginEntryPoint);
    if (symbol == nullptr) {
      throw Error("plugin " + p + ": no entry point '" + kPluginEntryPoint +
                  "' (declare it extern \"C\"; see curation/core/plugin.h)");
    }
    auto fn = reinterpret_cast<IkeerPluginRegisterFn>(symbol);
    const int rc = fn(context);
    if (rc != 0) {
      throw Error("plugin " + p + ": " + kPluginEntryPoint + " returned " + std::to_string(rc) +
                  " (built for another ikeer plug-in ABI? this ikeer has " +
                  std::to_string(IKEER_PLUGIN_ABI_VERSION) + ")");
    }
  }
}

}  // namespace ikeer::curation
