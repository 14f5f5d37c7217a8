// Where a stage's `keypoint_map` parameter points: shared by every stage that reads the map
// (ik_init, ikeer_refine, retarget_metrics) so they all resolve it the same way.
#pragma once

#include <filesystem>
#include <string>

#include "curation/core/job_resources.h"
#include "curation/core/params.h"

namespace ikeer::retarget {

// The shipped G1 <- SMPL-X map, relative to the configs folder.
inline constexpr char kDefaultKeypointMap[] = "keypoint_maps/g1_smplx.yaml";

// Absolute as given; else relative to the job's config folder; for the default value also the
// configs folder the robot description lives in (<configs>/robots/<robot>/robot.yaml). Throws
// Error naming `stage`, the value and every place tried.
std::filesystem::path ResolveKeypointMapPath(const curation::Params& params,
                                             const curation::JobResources& resources,
                                             const std::string& stage);

}  // namespace ikeer::retarget
