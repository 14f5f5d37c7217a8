// A source skeleton's joint frames (a BVH, io::JointMotion) as the SMPL-X body keypoints every
// retargeting stage reads, through the job's skeleton map (retarget/skeleton_map.h).
//
// Positions are taken as they are: p_WJ of the SMPL-X joint j = p_WJ of the source joint the map
// names for it. Orientations need one correction, because a joint orientation means "rotated
// from the skeleton's rest pose", and rest poses differ: SMPL-X's is a T-pose with the upper arms
// ~12 deg below horizontal and the legs straight down; CMU's has the arms horizontal and each
// leg splayed 20 deg outward. So
//     R_WJ(t) = R_WJsrc(t) · C_j,
// where C_j turns the SMPL-X rest bone of j onto the source's rest bone (the shortest rotation
// between the two directions, both in W): then a source at its own rest gives the keypoints of
// a SMPL-X body holding the source's rest pose, and the keypoint map's calibration applies
// unchanged. C_j is applied on the limbs, whose rest pose is a choice of the skeleton's author:
// collars, shoulders and elbows (bone to the next arm joint), hips and knees (to the next leg
// joint); a wrist takes its elbow's (the hand continues the forearm in both T-poses). The
// pelvis, spine, neck, head, ankles and feet keep C = I: at rest both skeletons stand upright,
// face forward and have their feet flat, and the direction from such a joint to its child says
// where the author put the joint (CMU's hips sit 5 cm in front of its root; its ankle is higher
// above the toe than SMPL-X's), not how the segment is turned.
//
// The subject's rest skeleton (bone lengths for scaling, rest segments for calibration) is the
// source's bones held the way SMPL-X's rest pose holds them: each bone of the source's rest pose
// turned back by its parent joint's correction (offset = C_pᵀ · source offset; lengths kept), so
// it is the pose in which the keypoints' orientations are all identity. SMPL-X joints the map
// does not name (jaw, eyes, fingers) hang off their parents with the neutral skeleton's offsets
// and are not computed.
#pragma once

#include <string>

#include "io/joint_motion.h"
#include "retarget/human_fk.h"
#include "retarget/skeleton_map.h"

namespace ikeer::retarget {

// The 22 SMPL-X body joints of `motion` through `map`. `source` names the motion in messages.
// Error (naming source and map) when the map lacks a body joint or names a joint the motion does
// not have (every gap listed), when the motion has no rest pose, or a value is not finite
// (naming the frame and joint).
HumanKeypoints MapJointMotion(const io::JointMotion& motion, const SkeletonMap& map,
                              const std::string& source);

// The rest skeleton MapJointMotion uses (see above), for tests and reports; `source_of` is the
// source joint of each SMPL-X body joint (SkeletonMap::Resolve).
SmplxSkeleton MappedRestSkeleton(const io::JointMotion& motion, const std::vector<int>& source_of,
                                 const std::string& source);

}  // namespace ikeer::retarget
