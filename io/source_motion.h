// One sequence's decoded source motion, in the layout its format delivers, and what the
// reports say about where it came from.
//
// Two layouts exist, and every later stage turns either into the same human keypoints
// (retarget/human_motion_fk.h):
//   smplx   SMPL-X parameters (BEAT2; AMASS SMPL-X and SMPL+H, widened to 55 joints), FK'd
//           with a rest skeleton;
//   joints  global joint frames of the source's own skeleton in the robot's world W (BVH),
//           mapped onto the SMPL-X joints by the job's skeleton map.
// Exactly one of them is set.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/joint_motion.h"
#include "io/smplx_motion.h"

namespace ikeer::io {

struct SourceMotion {
  std::optional<SmplxMotion> smplx;
  std::optional<JointMotion> joints;
  // The source skeleton: "smplx", "smplh", or the BVH skeleton's name as the corpus calls it
  // (the skeleton map's `skeleton`, e.g. "cmu"; "bvh" until a map names it).
  std::string skeleton;
  // Problems that do not stop the sequence (e.g. a BVH `Frames:` header that disagrees with the
  // data rows): recorded in the load stage's report entry.
  std::vector<std::string> warnings;

  int frames() const { return smplx ? smplx->frames() : joints ? joints->num_frames : 0; }
  double fps() const { return smplx ? smplx->fps : joints ? joints->fps : 0.0; }
};

// The skeleton name of a SMPL-family motion: "smplx" or "smplh".
inline std::string SkeletonName(const SmplxMotion& m) {
  return m.source_skeleton == SmplSkeleton::kSmplh ? "smplh" : "smplx";
}

}  // namespace ikeer::io
