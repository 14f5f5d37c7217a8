// The keypoint map's keypoints as IK tasks (ik_solver.h) with one stage's weights: what ik_init
// solves per frame and what the refinement's keypoint loss tracks.
//
//   IkSolver solver(robot.model, IkTasksFromMap(map, "ik_init"), IkOptions{});
#pragma once

#include <string>
#include <vector>

#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"

namespace ikeer::retarget {

// One task per keypoint, in map order, with the map's `stage` weights times the scales. Throws
// Error (from KeypointMap::Weights) for a stage the map has no weights for.
std::vector<IkTask> IkTasksFromMap(const KeypointMap& map, const std::string& stage,
                                   double position_scale = 1.0, double rotation_scale = 1.0);

}  // namespace ikeer::retarget
