#include "retarget/stages/keypoint_map_path.h"

#include <vector>

#include "io/error.h"
#include "retarget/robot_description.h"

namespace ikeer::retarget {
namespace fs = std::filesystem;

fs::path ResolveKeypointMapPath(const curation::Params& p, const curation::JobResources& r,
                                const std::string& stage) {
  const fs::path given = p.GetString("keypoint_map");
  if (given.is_absolute()) return given;
  std::vector<fs::path> tried;
  if (!r.config_dir.empty()) tried.push_back(fs::path(r.config_dir) / given);
  if (!p.IsSet("keypoint_map") && r.robot) {
    tried.push_back(r.robot->yaml_path.parent_path().parent_path().parent_path() / given);
  }
  if (tried.empty()) tried.push_back(given);
  for (const fs::path& candidate : tried) {
    if (fs::exists(candidate)) return candidate;
  }
  std::string list;
  for (const fs::path& t : tried) list += (list.empty() ? "" : ", ") + t.string();
  throw Error(stage + ": keypoint_map '" + given.string() + "' not found (tried " + list + ")");
}

}  // namespace ikeer::retarget
