#include "curation/core/stage_registry.h"

#include "io/error.h"

namespace ikeer::curation {

const char* DecisionName(Decision d) {
  switch (d) {
    case Decision::kKeep:
      return "keep";
    case Decision::kDrop:
      return "drop";
    case Decision::kFail:
      return "fail";
  }
  return "?";
}

void StageRegistry::Register(StageInfo info) {
  Check(!info.name.empty(), "a stage must have a name");
  Check(static_cast<bool>(info.create), "stage '" + info.name + "' has no factory");
  Check(stages_.count(info.name) == 0, "stage '" + info.name + "' is registered twice");
  std::string name = info.name;
  stages_.emplace(std::move(name), std::move(info));
}

const StageInfo* StageRegistry::Find(const std::string& name) const {
  auto it = stages_.find(name);
  return it == stages_.end() ? nullptr : &it->second;
}

std::vector<const StageInfo*> StageRegistry::All() const {
  std::vector<const StageInfo*> out;
  for (const auto& [name, info] : stages_) out.push_back(&info);
  return out;
}

std::vector<std::string> StageRegistry::Names() const {
  std::vector<std::string> out;
  for (const auto& [name, info] : stages_) out.push_back(name);
  return out;
}

}  // namespace ikeer::curation
