// Stage `human_plausibility`: drops source sequences whose human motion or audio cannot be a
// plausible, usable co-speech recording, before any retargeting work is spent on them.
//
// Runs after `load` (it reads the motion, seq.audio, seq.has_audio, seq.audio_overlap_s) and
// computes its own body-only keypoints the way `human_fk` does (curation::SequenceKeypoints:
// SMPL-X FK, or a BVH's joint frames through the skeleton map; robot Z-up frame), so it does
// not depend on `human_fk`. With `require_audio: false` a sequence without audio skips the
// audio checks ("not applicable", said in the Keep's details) instead of audio_missing. Checks, in
// this order, each with its own reason code; the first one that fails drops the sequence (so each
// defect gets one reason):
//   file level:   non_finite, too_short, frame_rate_mismatch,
//                 audio_missing, audio_silent, audio_no_overlap
//   motion level: root_teleport, twisted_limb, floating, ground_penetration, root_jerk,
//                 pelvis_height
// Every Drop carries the measured numbers in its metrics and a sentence in its details; a Keep
// carries the same metrics (for the report). Every motion-level Drop, and non_finite, also
// carries the frames at fault (StageResult::bad_frames, for the engine's `trim` policy); the
// other file-level drops concern the whole sequence and carry none:
//   non_finite          the frames with a NaN/inf in poses or trans
//   root_teleport       both frames of every too-fast pelvis step; a jump away and back within
//                       1 s takes the frames between along
//   twisted_limb        the frames where any of the four limb checks fails
//   floating            the airborne runs longer than max_float_s
//   ground_penetration  the frames with a body joint more than penetration_m inside the ground
//   root_jerk           the frames of every 1 s window whose mean jerk reaches the limit
//   pelvis_height       the frames with the pelvis outside the bounds
// The axial twist of an upper arm / thigh is unwrapped over time (one frame cannot tell a twist
// of 4 rad from one of 4 − 2π), so a limb turned past π is caught on every frame it stays there.
//
// The ground is a scene (filters/ground_scene.h): param `scene`, an OctoMap .bt file of the
// capture space (path relative to the job file; W = the keypoints' frame, Z up, metres; moved
// up by `scene_offset_z_m`), taken literally; or, by default, a flat floor at the per-sequence
// median over frames of the lowest foot joint height (ankles 7/8, feet 10/11). BEAT2 captures
// do not put the floor exactly at z = 0, and a speaker stands on the floor for most of a
// recording: the median stays on the floor while fewer than half of the frames are defective.
// Per frame, with g(p) = the scene's GroundHeightBelow(p):
//   foot clearance = min over the four foot joints of p.z − g(p)  (floating; nothing below a
//                    foot within the scene's range counts as that range of clearance)
//   sink           = max over the 22 body joints of g(p) − p.z    (ground_penetration: how deep
//                    a joint is inside the solid)
//   pelvis height  = pelvis z − g(lowest foot joint)              (the support the feet are on,
//                    so a table top under the pelvis does not count)
// metric ground_z_m is the median over frames of that support height.
// A scene that cannot be loaded is a config error at job validation; a stage made without
// validation fails every sequence with reason scene_unreadable, naming the file.
#pragma once

#include "curation/core/stage.h"

namespace ikeer::filters {

curation::StageInfo HumanPlausibilityStageInfo();

}  // namespace ikeer::filters
