// The built-in losses of the ikeer_refine objective (one file each in this folder) and the
// function that registers them. Each loss's cost is documented in its LossInfo doc and at its
// definition; weights are given per loss in the job file.
//
//   keypoints           Σ_t keypoint tracking of ik_init with the map's `refine` weights
//   energy_envelope     L_EE = 1 − NCC(E_m, E_a) as per-frame residuals (energy_envelope.h)
//   joint_limits        soft margin inside the URDF bounds (the bounds themselves are hard)
//   joint_velocity      |q̇| beyond the URDF velocity limits
//   foot_contact        robot soles on the ground while the human foot is in contact
//   skating             no horizontal sole motion while the human foot is in contact
//   smoothness          joint and root accelerations
//   self_collision      capsule pairs of the robot's collision file kept a margin apart
#pragma once

#include "retarget/stages/losses/loss_registry.h"

namespace ikeer::retarget {

LossInfo KeypointLossInfo();
LossInfo EnergyEnvelopeLossInfo();
LossInfo JointLimitLossInfo();
LossInfo JointVelocityLossInfo();
LossInfo FootContactLossInfo();
LossInfo SkatingLossInfo();
LossInfo SmoothnessLossInfo();
LossInfo SelfCollisionLossInfo();
LossInfo ZmpLossInfo();

// Registers every loss above. Throws Error if one of the names is already taken.
void RegisterBuiltinLosses(LossRegistry* registry);

}  // namespace ikeer::retarget
