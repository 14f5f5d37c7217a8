// What `ikeer view` and `ikeer render` show, gathered from a run folder: the listings, the job
// the run was made with (run.json records it), the robot (meshes or capsules), and per sample
// the FK poses, series, cuts, speech and the scaled human targets (curation/view/view_data.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "curation/view/view_page.h"

namespace ikeer::cli {

struct ViewBuildOptions {
  std::filesystem::path run_dir;
  std::vector<std::string> samples;  // keys to embed; empty = every sample of the manifest
  std::filesystem::path meshes;      // STL folder; empty = the robot's capsules
  bool human = true;                 // recompute the scaled human targets
};

// Throws curation::ConfigError for a folder that is not a run, an unknown sample key or an
// unusable mesh folder (before any sample is read); Error for a broken shard.
curation::view::ViewRun BuildViewRun(const ViewBuildOptions& options);

}  // namespace ikeer::cli
