// The catalogue of stages a job may name: built-ins plus whatever plug-ins registered.
//
// Thread-safety: registration happens at start-up on one thread (built-ins, then plug-ins);
// afterwards the registry is only read.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "curation/core/stage.h"

namespace ikeer::curation {

class StageRegistry {
 public:
  // Error if the name is taken (a plug-in cannot silently replace a built-in).
  void Register(StageInfo info);
  const StageInfo* Find(const std::string& name) const;
  // Sorted by name.
  std::vector<const StageInfo*> All() const;
  std::vector<std::string> Names() const;

 private:
  std::map<std::string, StageInfo> stages_;
};

}  // namespace ikeer::curation
