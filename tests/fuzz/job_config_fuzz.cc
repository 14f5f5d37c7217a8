// Fuzz target: a job file plus `--set` overrides (curation/job_config.h LoadJobConfig), with the
// built-in stages and losses registered as `ikeer run` has them. Input layout: the YAML text,
// then optionally a line `#--set` followed by one override ("key.path=value") per line.
// yaml-cpp parses; the validator walks the tree, applies overrides, resolves every stage's
// declared parameters and orders the graph; an accepted job must give its config hash.
#include <cstdint>
#include <string>
#include <vector>

#include "curation/builtins/builtin_stages.h"
#include "curation/job_config.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer;
  static const curation::JobRegistries* registries =
      new curation::JobRegistries(curation::BuiltinRegistries());
  const std::vector<std::string_view> parts =
      fuzz::SplitSections(std::string_view(reinterpret_cast<const char*>(data), size), "#--set");
  std::vector<std::string> overrides;
  for (size_t p = 1; p < parts.size(); ++p) {
    size_t start = 0;
    const std::string_view text = parts[p];
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      if (end > start) overrides.emplace_back(text.substr(start, end - start));
      start = end + 1;
    }
  }
  const std::string job = fuzz::WriteScratch("job.yaml", parts[0]).string();
  IKEER_FUZZ_EXPECT_ERROR({
    (void)curation::ReadPluginList(job, overrides);
    const curation::JobConfig config =
        curation::LoadJobConfig(job, overrides, registries->stages, registries->extensions.get());
    (void)config.Hash();
  });
  return 0;
}
