// A skeleton map: for each SMPL-X joint the keypoint maps use, the joint of another skeleton
// (a BVH's) that stands for it, so the retargeting stages can run on any source skeleton
// without knowing its names.
//
// File (YAML, e.g. configs/skeleton_maps/cmu.yaml):
//   skeleton: cmu                 # a name for messages and reports
//   joints:                       # SMPL-X joint name -> source joint name
//     pelvis: Hips
//     left_hip: LeftUpLeg
//     ...
// SMPL-X names are checked against retarget/smplx_skeleton.h; source names are taken as
// written (they may hold spaces or colons: quote them in YAML). Two SMPL-X joints may not share
// a source joint. Errors name the file and key (retarget/yaml_file_reader.h).
//
// Immutable after Load; safe to share between threads.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace ikeer::retarget {

class SkeletonMap {
 public:
  static SkeletonMap Load(const std::filesystem::path& yaml_path);

  const std::string& skeleton() const { return skeleton_; }
  const std::filesystem::path& path() const { return path_; }
  // (SMPL-X joint index, source joint name), ascending by SMPL-X index.
  const std::vector<std::pair<int, std::string>>& joints() const { return joints_; }
  // The source joint for SMPL-X joint `smplx_joint`, or nullptr when the map has none.
  const std::string* SourceFor(int smplx_joint) const;

  // For each of `needed` (SMPL-X joint indices), the index in `source_joints` (a BVH's joint
  // names) of the joint standing for it. Error, naming `source` and the map file and listing
  // every gap at once: SMPL-X joints the map has no entry for, and mapped joints the source
  // skeleton lacks (with the source's joint names, to help fix the map).
  std::vector<int> Resolve(const std::vector<std::string>& source_joints,
                           const std::vector<int>& needed, const std::string& source) const;

 private:
  std::string skeleton_;
  std::filesystem::path path_;
  std::vector<std::pair<int, std::string>> joints_;
};

}  // namespace ikeer::retarget
