// In-process stage runs for tests: the built-in stages, the project's G1, and the first clean
// sequence of a demo corpus carried through a list of stages — the set-up every stage test needs.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "curation/core/sequence.h"
#include "curation/core/stage.h"
#include "curation/core/stage_registry.h"

namespace ikeer::testing {

class StageHarness {
 public:
  // Registers the built-in stages; resources hold the shipped G1 and the configs folder.
  StageHarness();

  // A stage with its defaults, `overrides` ("param=yaml value") applied and validated.
  std::unique_ptr<curation::Stage> Make(const std::string& name,
                                        const std::vector<std::string>& overrides = {}) const;

  // Id of the first sequence the demo corpus's `defects.json` calls clean ("" if none).
  static std::string CleanSequenceId(const std::filesystem::path& corpus);
  // The first sequence `defects.json` calls clean, run through `stages` (each must keep it).
  curation::Sequence CleanSequence(const std::filesystem::path& corpus,
                                   const std::vector<std::string>& stages) const;

  // The `retarget_metrics` stage's metrics of `seq` (which must be kept).
  curation::Metrics Measure(curation::Sequence seq) const;

  const curation::StageRegistry& registry() const { return registry_; }
  const curation::JobResources& resources() const { return resources_; }
  // For tests that give the stages a corpus, a skeleton map or a rate (stages made afterwards
  // see them).
  curation::JobResources& mutable_resources() { return resources_; }

 private:
  curation::StageRegistry registry_;
  curation::JobResources resources_;
};

}  // namespace ikeer::testing
