#include "curation/stages/builtin_stages.h"

#include "curation/stages/load_stage.h"
#include "retarget/stages/human_fk_stage.h"
#include "retarget/stages/ik_init_stage.h"

namespace ikeer::curation {

void RegisterBuiltinStages(StageRegistry* registry) {
  registry->Register(LoadStageInfo());
  registry->Register(retarget::HumanFkStageInfo());
  registry->Register(retarget::IkInitStageInfo());
}

}  // namespace ikeer::curation
