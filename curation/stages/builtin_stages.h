// The stages that ship with ikeer, registered in one place (plug-ins add theirs at start-up).
#pragma once

#include "curation/core/stage_registry.h"

namespace ikeer::curation {

void RegisterBuiltinStages(StageRegistry* registry);

}  // namespace ikeer::curation
