// The human keypoints of a loaded sequence, whatever its source format: the one place where
// the format's layout (SMPL-X parameters or a skeleton's joint frames) becomes the SMPL-X-joint
// keypoints every later stage reads. `human_fk` stores them as seq.human; `human_plausibility`
// computes its body-only set the same way, so both always agree.
#pragma once

#include "curation/core/job_resources.h"
#include "curation/core/sequence.h"
#include "retarget/human_fk.h"

namespace ikeer::curation {

// SMPL-X motion: FK on the subject's rest skeleton (the job's body model and the sequence's
// betas, else the neutral skeleton) with `options`. Joint frames: the job's skeleton map
// (retarget/joint_motion_keypoints.h; the 22 body joints, whatever `options` asks). Throws Error
// when the sequence has no motion, a joint-frame sequence has no skeleton map, or the FK does.
retarget::HumanKeypoints SequenceKeypoints(const Sequence& seq, const JobResources& resources,
                                           const retarget::HumanFkOptions& options);

}  // namespace ikeer::curation
