// Stage `human_fk`: global joint positions and orientations of the human, in the robot's
// Z-up world frame, from the SMPL-X parameters the `load` stage decoded.
//
// Uses the job's SMPL-X body model (per-sequence betas) when one is configured, otherwise the
// built-in neutral skeleton (documented fallback; bone lengths then ignore the subject's shape).
#pragma once

#include "curation/core/stage.h"

namespace ikeer::retarget {

curation::StageInfo HumanFkStageInfo();

}  // namespace ikeer::retarget
