// Fuzz target: a keypoint map (retarget/keypoint_map.h KeypointMap::Load) resolved against the
// project's G1 description (loaded once): links, named points, SMPL-X joint names, weights per
// stage and the calibration pose, whose FK gives the rigid offsets and segment lengths.
#include <cstdint>

#include "fuzz_util.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer;
  static const retarget::RobotDescription* g1 =
      new retarget::RobotDescription(retarget::LoadRobotDescription(
          fuzz::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml"));
  const std::filesystem::path map =
      fuzz::WriteScratch("map.yaml", std::string_view(reinterpret_cast<const char*>(data), size));
  IKEER_FUZZ_EXPECT_ERROR({ (void)retarget::KeypointMap::Load(map, *g1); });
  return 0;
}
