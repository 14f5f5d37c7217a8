// Stage `human_plausibility`: drops source sequences whose human motion or audio cannot be a
// plausible, usable co-speech recording, before any retargeting work is spent on them.
//
// Runs after `load` (it reads seq.motion, seq.audio, seq.has_audio, seq.audio_overlap_s) and
// computes its own body-only FK (retarget::ComputeHumanKeypoints, robot Z-up frame), so it does
// not depend on `human_fk`. Checks, in this order, each with its own reason code; the first one
// that fails drops the sequence (so each defect gets one reason):
//   file level:   non_finite, too_short, frame_rate_mismatch,
//                 audio_missing, audio_silent, audio_no_overlap
//   motion level: root_teleport, twisted_limb, floating, ground_penetration, root_jerk,
//                 pelvis_height
// Every Drop carries the measured numbers in its metrics and a sentence in its details; a Keep
// carries the same metrics (for the report).
//
// The ground is estimated per sequence as the median over frames of the lowest foot joint
// height (ankles 7/8, feet 10/11): a speaker stands on the floor for most of a recording, and
// the median stays on the floor as long as less than half of the frames are defective (a 5th
// percentile would follow a penetration that covers more than 5 % of the frames).
// TODO(scene): the OctoMap scene (real floor, steps, chairs) belongs here; when it lands, take
// the ground height under each foot from it instead of the per-sequence estimate.
#pragma once

#include "curation/core/stage.h"

namespace ikeer::filters {

curation::StageInfo HumanPlausibilityStageInfo();

}  // namespace ikeer::filters
