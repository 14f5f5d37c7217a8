#include "curation/core/sequence_keypoints.h"

#include "io/error.h"
#include "retarget/joint_motion_keypoints.h"
#include "retarget/smplx_body_model.h"

namespace ikeer::curation {

retarget::HumanKeypoints SequenceKeypoints(const Sequence& seq, const JobResources& r,
                                           const retarget::HumanFkOptions& options) {
  if (seq.motion) {
    const retarget::SmplxSkeleton skeleton =
        retarget::SkeletonForMotion(*seq.motion, r.body_model.get());
    return retarget::ComputeHumanKeypoints(*seq.motion, skeleton, options);
  }
  if (seq.joints) {
    if (r.skeleton_map == nullptr) {
      throw Error(seq.ref.motion_path +
                  ": joint frames need the corpus's skeleton map (corpus.skeleton_map)");
    }
    return retarget::MapJointMotion(*seq.joints, *r.skeleton_map, seq.ref.motion_path);
  }
  throw Error(seq.ref.id + ": no motion (the load stage has not run)");
}

}  // namespace ikeer::curation
