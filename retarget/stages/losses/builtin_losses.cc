#include "retarget/stages/losses/builtin_losses.h"

namespace ikeer::retarget {

void RegisterBuiltinLosses(LossRegistry* registry) {
  registry->Register(KeypointLossInfo());
  registry->Register(EnergyEnvelopeLossInfo());
  registry->Register(JointLimitLossInfo());
  registry->Register(JointVelocityLossInfo());
  registry->Register(FootContactLossInfo());
  registry->Register(SkatingLossInfo());
  registry->Register(SmoothnessLossInfo());
  registry->Register(SelfCollisionLossInfo());
  registry->Register(ZmpLossInfo());
}

}  // namespace ikeer::retarget
