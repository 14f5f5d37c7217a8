// Stage `retarget_targets`: makes the sequence's retarget inputs (seq.retarget) once, from the
// human's global joint frames (`human_fk`) and the job's `retarget:` section — the human's foot
// contacts and ground (ground_contact.h), the human -> robot scaling (human_scaling.h) and the
// per-frame keypoint targets (retarget_targets.h). Every later stage that retargets (ik_init,
// ikeer_refine) or measures against the targets (robot_attributes, retarget_metrics) reads
// these, so all of them — and every trimmed piece — see the same values.
//
// Metrics: ground_z_m (the human foot joints' floor, W), ground_shift_m, ground_from_contacts,
// contact_frac_left / contact_frac_right, scale_root, scale_<chain>.
#pragma once

#include "curation/core/stage.h"

namespace ikeer::retarget {

curation::StageInfo RetargetTargetsStageInfo();

}  // namespace ikeer::retarget
