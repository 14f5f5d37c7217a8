// Fuzz target: a skeleton map (retarget/skeleton_map.h SkeletonMap::Load) applied to a BVH
// skeleton the way a BVH job does (io/bvh_corpus.cc, retarget/joint_motion_keypoints.h): the
// BVH parsed, its forward kinematics at the CMU job's unit (configs/bvh_cmu_g1.yaml), the map
// resolved against its joint names and MapJointMotion's SMPL-X body keypoints.
// Input layout: the map YAML, a line `#==bvh==`, the BVH file (without it: the map alone).
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "io/bvh.h"
#include "io/bvh_fk.h"
#include "retarget/joint_motion_keypoints.h"
#include "retarget/skeleton_map.h"
#include "retarget/smplx_skeleton.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::vector<std::string_view> parts = fuzz::SplitSections(input, "#==bvh==");
  const std::filesystem::path map_path = fuzz::WriteScratch("map.yaml", parts[0]);
  IKEER_FUZZ_EXPECT_ERROR({
    const retarget::SkeletonMap map = retarget::SkeletonMap::Load(map_path);
    for (const auto& entry : map.joints()) {  // (no structured binding: this is a macro argument)
      const std::string* source = map.SourceFor(entry.first);
      if (source == nullptr || *source != entry.second) {
        fuzz::Unexpected("SkeletonMap::SourceFor disagrees with joints()");
      }
    }
    if (parts.size() > 1) {
      const io::BvhFile bvh = io::ParseBvh(parts[1], "fuzz.bvh");
      io::BvhFkOptions fk;
      fk.unit_m = 0.056444;
      const io::JointMotion motion = io::BvhForwardKinematics(bvh, fk);
      const retarget::HumanKeypoints keypoints = retarget::MapJointMotion(motion, map, "fuzz.bvh");
      if (keypoints.num_frames() != motion.num_frames) {
        fuzz::Unexpected("MapJointMotion changed the number of frames");
      }
    }
  });
  return 0;
}
