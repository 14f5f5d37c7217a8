#include "retarget/stages/losses/loss_registry.h"

#include "io/error.h"

namespace ikeer::retarget {

void LossRegistry::Register(LossInfo info) {
  if (info.name.empty()) throw Error("LossRegistry: a loss needs a name");
  if (!info.create) throw Error("LossRegistry: loss '" + info.name + "' has no factory");
  if (losses_.count(info.name) > 0) {
    throw Error("LossRegistry: loss '" + info.name + "' is registered twice");
  }
  std::string name = info.name;
  losses_.emplace(std::move(name), std::move(info));
}

const LossInfo* LossRegistry::Find(const std::string& name) const {
  auto it = losses_.find(name);
  return it == losses_.end() ? nullptr : &it->second;
}

std::vector<const LossInfo*> LossRegistry::All() const {
  std::vector<const LossInfo*> out;
  for (const auto& [name, info] : losses_) out.push_back(&info);
  return out;
}

std::vector<std::string> LossRegistry::Names() const {
  std::vector<std::string> out;
  for (const auto& [name, info] : losses_) out.push_back(name);
  return out;
}

}  // namespace ikeer::retarget
