// Where everything ikeer ships is wired together: the built-in stages, the extension points
// they offer (ikeer_refine's losses, with the built-in losses in it) and the corpus formats.
// The engine (curation/) never names a concrete stage; the commands and tests start here.
#pragma once

#include "curation/core/stage_registry.h"
#include "curation/open_job.h"

namespace ikeer::curation {

// The built-in stages alone.
void RegisterBuiltinStages(StageRegistry* registry);

// Everything a job may use before its plug-ins: the built-in stages, an Extensions holding
// "losses" (retarget::LossRegistry with the built-in losses), the built-in corpus formats.
JobRegistries BuiltinRegistries();

}  // namespace ikeer::curation
