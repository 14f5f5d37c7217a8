// Orders a job's stages into the sequence they run in, from the `needs` each one declares.
//
// Every sequence flows through the stages one after another (a stage may only rely on what the
// stages it needs have written into the record), so the graph is linearised once per job: a
// stable topological order — among stages whose needs are met, the one written first runs
// first. A need that names no stage of the job, or a cycle, is an Error naming the stages.
#pragma once

#include <vector>

#include "curation/job_config.h"

namespace ikeer::curation {

std::vector<StageConfig> OrderStages(const std::vector<StageConfig>& written);

}  // namespace ikeer::curation
