// The losses the ikeer_refine stage can use, by name: the built-ins (builtin_losses.h) plus
// whatever plug-ins register (curation/core/plugin.h). Filled before the job is validated,
// then only read (thread-safe for concurrent reads).
//
//   LossRegistry registry;
//   RegisterBuiltinLosses(&registry);
//   const LossInfo* info = registry.Find("energy_envelope");   // null when unknown
#pragma once

#include <map>
#include <string>
#include <vector>

#include "retarget/stages/losses/loss.h"

namespace ikeer::retarget {

// The name under which the job's Extensions hold the loss registry (curation/core/extensions.h).
inline constexpr char kLossesExtension[] = "losses";

class LossRegistry {
 public:
  // Throws Error when the name is empty or taken, or the info has no factory.
  void Register(LossInfo info);
  const LossInfo* Find(const std::string& name) const;
  std::vector<const LossInfo*> All() const;  // sorted by name
  std::vector<std::string> Names() const;    // sorted

 private:
  std::map<std::string, LossInfo> losses_;
};

}  // namespace ikeer::retarget
