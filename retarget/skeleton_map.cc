#include "retarget/skeleton_map.h"

#include <algorithm>
#include <map>
#include <set>

#include "io/error.h"
#include "retarget/smplx_skeleton.h"
#include "retarget/yaml_file_reader.h"

namespace ikeer::retarget {

SkeletonMap SkeletonMap::Load(const std::filesystem::path& yaml_path) {
  const YamlFileReader r(yaml_path, "skeleton map");
  const YAML::Node root = r.Load();
  r.CheckKeys(root, "", {"skeleton", "joints"});
  SkeletonMap map;
  map.path_ = yaml_path;
  map.skeleton_ = r.String(r.Require(root, "", "skeleton"), "skeleton");
  const YAML::Node joints = r.Require(root, "", "joints");
  if (!joints.IsMap() || joints.size() == 0) r.Fail("joints", "must be a non-empty mapping");
  std::map<std::string, std::string> smplx_of_source;
  std::set<int> mapped;
  for (const auto& entry : joints) {
    // Key(): a complex key (`? [a, b]: x`) is refused by name, not as yaml-cpp's "bad
    // conversion".
    const std::string smplx = r.Key(entry.first, "joints");
    const std::string key = "joints." + smplx;
    int index = -1;
    try {
      index = SmplxJointIndex(smplx);
    } catch (const Error&) {
      r.Fail(key, "not an SMPL-X joint name (e.g. pelvis, left_knee, spine3, right_wrist)");
    }
    // yaml-cpp keeps both entries of a repeated key; one of them would silently be used.
    if (!mapped.insert(index).second) r.Fail(key, "given twice");
    const std::string source = r.String(entry.second, key);
    const auto [it, fresh] = smplx_of_source.emplace(source, smplx);
    if (!fresh) r.Fail(key, "'" + source + "' already stands for " + it->second);
    map.joints_.emplace_back(index, source);
  }
  std::sort(map.joints_.begin(), map.joints_.end());
  return map;
}

const std::string* SkeletonMap::SourceFor(int smplx_joint) const {
  for (const auto& [j, name] : joints_) {
    if (j == smplx_joint) return &name;
  }
  return nullptr;
}

std::vector<int> SkeletonMap::Resolve(const std::vector<std::string>& source_joints,
                                      const std::vector<int>& needed,
                                      const std::string& source) const {
  std::vector<int> out;
  std::vector<std::string> unmapped, absent;
  for (int j : needed) {
    const std::string* name = SourceFor(j);
    if (name == nullptr) {
      unmapped.emplace_back(SmplxJointName(j));
      out.push_back(-1);
      continue;
    }
    const auto it = std::find(source_joints.begin(), source_joints.end(), *name);
    if (it == source_joints.end()) {
      absent.push_back("'" + *name + "' (for " + std::string(SmplxJointName(j)) + ")");
      out.push_back(-1);
      continue;
    }
    out.push_back(static_cast<int>(it - source_joints.begin()));
  }
  if (unmapped.empty() && absent.empty()) return out;
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  std::string msg = source + ": skeleton map " + path_.string() + " (" + skeleton_ +
                    ") does not cover this skeleton:";
  if (!absent.empty()) msg += " joints missing from the file: " + join(absent) + ";";
  if (!unmapped.empty()) msg += " SMPL-X joints the map has no entry for: " + join(unmapped) + ";";
  msg += " the file's joints are: " + join(source_joints);
  throw Error(msg);
}

}  // namespace ikeer::retarget
