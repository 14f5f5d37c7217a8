#include "curation/builtins/builtin_stages.h"

#include <memory>

#include "curation/stages/load_stage.h"
#include "filters/human_plausibility_stage.h"
#include "filters/robot_attributes_stage.h"
#include "retarget/stages/human_fk_stage.h"
#include "retarget/stages/ik_init_stage.h"
#include "retarget/stages/ikeer_refine_stage.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/loss_registry.h"
#include "retarget/stages/retarget_metrics_stage.h"
#include "retarget/stages/retarget_targets_stage.h"

namespace ikeer::curation {

void RegisterBuiltinStages(StageRegistry* registry) {
  registry->Register(LoadStageInfo());
  registry->Register(filters::HumanPlausibilityStageInfo());
  registry->Register(retarget::HumanFkStageInfo());
  registry->Register(retarget::RetargetTargetsStageInfo());
  registry->Register(retarget::IkInitStageInfo());
  registry->Register(retarget::IkeerRefineStageInfo());
  registry->Register(retarget::RetargetMetricsStageInfo());
  registry->Register(filters::RobotAttributesStageInfo());
}

JobRegistries BuiltinRegistries() {
  JobRegistries r;
  RegisterBuiltinStages(&r.stages);
  auto losses = std::make_shared<retarget::LossRegistry>();
  retarget::RegisterBuiltinLosses(losses.get());
  r.extensions->Provide(retarget::kLossesExtension, losses);
  return r;
}

}  // namespace ikeer::curation
