// The project's G1 description (configs/robots/unitree_g1_29dof) and its SMPL-X keypoint map,
// loaded once per test process and shared by the tests that need the real robot.
#pragma once

#include "common/test_util.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"

namespace ikeer::testing {

inline const retarget::RobotDescription& G1() {
  static const retarget::RobotDescription* g1 = new retarget::RobotDescription(
      retarget::LoadRobotDescription(SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml"));
  return *g1;
}

inline const retarget::KeypointMap& G1Map() {
  static const retarget::KeypointMap* map = new retarget::KeypointMap(
      retarget::KeypointMap::Load(SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", G1()));
  return *map;
}

}  // namespace ikeer::testing
