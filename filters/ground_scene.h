// The capture space's solid ground for the `human_plausibility` checks: what a foot stands on
// (the floor, a stage platform, steps) and what a body part would sink into. Either an OctoMap
// occupancy tree of the space (a `.bt` file; occupied voxels are solid, free and unknown ones
// are air) or a flat floor (the half-space below a height), the stage's default.
//
// Frame W: the human keypoints' world frame, as retarget::ComputeHumanKeypoints gives them
// (the robot's convention: Z up, metres). A `.bt` scene is taken literally in W; `Shifted(dz)`
// moves it up by dz (for a corpus whose floor is not at z = 0).
//
// The one query, GroundHeightBelow(p_W), is the height of the solid surface that p_W stands on
// or is buried in:
//   * p_W in air: a ray cast straight down from p_W (octomap::OcTree::castRay); the top face of
//     the first occupied voxel it meets within max_drop_m; none when it meets nothing.
//   * p_W inside a solid: the top of the solid column it is in (climbing voxel by voxel, at most
//     max_drop_m), so `GroundHeightBelow(p) - p.z() > 0` is how deep p has sunk in. A ray cast
//     from a fixed height above p instead would either miss deep penetrations (small offset)
//     or mistake a table top above a seated person's knee for the ground (large offset).
// Heights from a tree are voxel faces (multiples of its resolution); the flat floor is exact.
//
//   auto scene = filters::GroundScene::FromBoxes({floor_box, platform_box}, 0.05);
//   scene.Save("stage.bt");
//   const auto s = filters::GroundScene::Load("stage.bt").Shifted(0.02);
//   if (auto z = s.GroundHeightBelow(p_WF)) clearance = p_WF.z() - *z;
//
// Thread-safety: a GroundScene is immutable; copies share the tree; const methods are safe
// from any number of threads (octomap's search and castRay only read the tree).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}  // namespace octomap

namespace ikeer::filters {

class GroundScene {
 public:
  // How far below (or, inside a solid, above) a point the query looks (metres).
  static constexpr double kDefaultMaxDropM = 5.0;

  // The half-space z <= height_m (exact, unbounded horizontally).
  static GroundScene FlatFloor(double height_m);

  // A tree of `resolution_m` whose occupied voxels are those with their centre inside one of the
  // boxes (closed, in W). Box faces on multiples of the resolution are reproduced exactly.
  // Throws Error for a resolution that is not positive and finite, or a box that is empty or not
  // finite.
  static GroundScene FromBoxes(const std::vector<Eigen::AlignedBox3d>& solids_W,
                               double resolution_m);

  // Takes ownership of a tree (e.g. one built from a point cloud). Throws Error when null.
  static GroundScene FromTree(std::unique_ptr<octomap::OcTree> tree, std::string source = "");

  // Reads an OctoMap binary file (.bt, as octomap's writeBinary / octovis write it). Throws
  // Error naming the file when it is missing, unreadable, not a .bt tree or corrupt (truncated,
  // inconsistent node count): the structure is checked before octomap parses it, because
  // octomap's reader trusts the stream and reads past the end of a truncated file.
  static GroundScene Load(const std::filesystem::path& bt_file);

  // Writes the tree as a .bt file (atomically: temporary name, then rename). Throws Error naming
  // the file when it cannot be written, or for a flat floor (it has no tree).
  void Save(const std::filesystem::path& bt_file) const;

  // The same scene moved up by dz metres (a tree keeps its voxels; queries subtract dz first).
  GroundScene Shifted(double dz) const;
  // The same scene with another query range (metres, > 0).
  GroundScene WithMaxDrop(double max_drop_m) const;

  // See the file comment. Non-finite p_W, or a p_W outside the tree's key range: none.
  std::optional<double> GroundHeightBelow(const Eigen::Vector3d& p_W) const;

  bool is_flat_floor() const { return tree_ == nullptr; }
  double resolution_m() const;  // 0 for a flat floor
  double offset_z_m() const { return offset_z_; }
  double max_drop_m() const { return max_drop_; }
  // Occupied leaves of the tree (after pruning; 0 for a flat floor).
  size_t occupied_leaves() const;
  const octomap::OcTree* tree() const { return tree_.get(); }
  // "flat floor at z = 0.000 m" / "OctoMap scene stage.bt (res 0.050 m, +0.020 m)".
  std::string Describe() const;

 private:
  GroundScene() = default;

  std::shared_ptr<const octomap::OcTree> tree_;  // null: flat floor at floor_z_
  double floor_z_ = 0.0;
  double offset_z_ = 0.0;
  double max_drop_ = kDefaultMaxDropM;
  std::string source_;
};

}  // namespace ikeer::filters
