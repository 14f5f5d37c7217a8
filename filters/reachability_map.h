// Reachability maps: for each end effector (a named point of robot.yaml such as a hand centre,
// or a URDF link's origin such as the wrist yaw link the keypoint map's wrists track) an OctoMap
// octree whose occupied leaves are the positions the effector can reach, expressed in the
// robot's root (pelvis) frame R. Used to tell whether a scaled human target (a wrist) is
// out of the robot's reach before any IK is spent on it (stage robot_attributes), and drawn by
// `ikeer workspace` (the human-vs-robot reach picture).
//
// A map is built by Monte-Carlo sampling of the joint space: only the joints on the chain from
// the root to the effector's body move (each uniform within its URDF limits, continuous joints
// over [-pi, pi]); every other joint stays at 0. For the G1's hands the chain includes the three
// waist joints, so the map is everything some waist + arm configuration reaches (the waist yaw
// swings a hand well behind and across the body). FK of the effector, expressed in R, marks the
// leaf containing it occupied. The sampling is a pure function of the robot, the effector and
// the options (std::mt19937_64 seeded from options.seed and the effector's name, so a map does
// not depend on the other effectors built with it), and the leaves are inserted once each in key
// order, so the same options give the same .bt bytes.
//
//   filters::ReachabilityOptions opts;                       // defaults: see below
//   auto maps = filters::ReachabilityMaps::LoadOrBuild(*resources.robot, resources.robot_hash,
//                                                      {"left_hand_center", "right_hand_center"},
//                                                      opts, resources.cache_dir);
//   const bool ok = maps->Reachable(0, p_RE);               // p_RE in the root frame
//
// Cache layout: <cache_dir>/reachability/<key>/<point>.bt plus manifest.json (the key, the
// options, each file's SHA-256; written last, so it marks a complete set), key = 16 hex digits
// of the SHA-256 of (format version, robot hash, samples, resolution, seed, effector names).
// tolerance_m is not in the key: it only changes queries. The engine's cache_dir is OUT/cache
// (curation/runner.cc sets JobResources::cache_dir = <output dir>/cache), so a run folder keeps
// its maps across resumed runs, and a changed robot or option builds new ones next to the old.
//
// Debian's liboctomap prints progress lines (" done.", "Reading binary octree type OcTree") on
// stderr when it writes or reads a .bt; they are the library's, not warnings.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace ikeer::retarget {
struct RobotDescription;
}  // namespace ikeer::retarget

namespace ikeer::filters {

struct ReachabilityOptions {
  // Joint-space samples per effector. With the resolution below both G1 hands build in about a
  // second (in parallel, on a loaded 2-core machine) and the effector at a random configuration
  // (not in the sample set) lands within tolerance of an occupied leaf > 99 % of the time: 99.6 %
  // for the hand centres, 99.85 % for the wrist yaw links (tests/filters/reachability_map_test.cc).
  int64_t samples = 200000;
  double resolution_m = 0.02;  // octree leaf size (metres)
  uint64_t seed = 1;           // std::mt19937_64
  // A target within this distance (metres) of an occupied leaf's centre counts as reachable:
  // the sampling leaves holes of about one leaf in the interior and the boundary is only known
  // to a leaf, so a tolerance below the leaf size would call reachable positions unreachable.
  double tolerance_m = 0.03;
};

// One octomap::OcTree per end effector of its reachable positions p_RE, in the root frame.
// Immutable once built: const methods are safe from any number of threads.
class ReachabilityMaps {
 public:
  // Builds the maps by sampling (see the file comment), one thread per effector.
  // `effector_points`: robot.yaml point names or URDF link names (a point wins when both exist);
  // they name the .bt files, so they must be [A-Za-z0-9_.-]. Throws ikeer::Error naming an
  // unknown or repeated effector or an invalid option (samples < 1, resolution_m not positive
  // and finite, tolerance_m negative or not finite).
  static ReachabilityMaps Build(const retarget::RobotDescription& robot,
                                const std::vector<std::string>& effector_points,
                                const ReachabilityOptions& options);

  // Loads the maps from cache_dir/reachability/<key>/ when its manifest is there and every .bt
  // file has the SHA-256 the manifest records and parses at the expected resolution; otherwise
  // builds them and writes the files (each to a unique temporary name, then renamed into place,
  // the manifest last, so another thread or process never reads a half-written set). A damaged
  // set (a file missing, truncated, altered, unparsable) is rebuilt with a warning on stderr
  // naming the file; a folder without a manifest is rebuilt quietly. An empty cache_dir or
  // robot_hash builds without caching (nothing to key it by). If the cache cannot be written,
  // a warning is printed and the built maps are returned.
  // Thread-safe, and meant to be called from each stage instance's constructor: concurrent
  // calls in one process with the same cache folder share one load or build (the first caller
  // works, the others wait and get the same object, for as long as anyone holds it). Separate
  // processes may build the same key at once; their files are identical bytes and each rename
  // is atomic.
  static std::shared_ptr<const ReachabilityMaps> LoadOrBuild(
      const retarget::RobotDescription& robot, const std::string& robot_hash,
      const std::vector<std::string>& effector_points, const ReachabilityOptions& options,
      const std::filesystem::path& cache_dir);

  // The cache key of (robot_hash, options, effector_points): 16 lower-case hex digits.
  static std::string CacheKey(const std::string& robot_hash, const ReachabilityOptions& options,
                              const std::vector<std::string>& effector_points);

  // The folder LoadOrBuild reads and writes: cache_dir/reachability/<CacheKey(...)>.
  static std::filesystem::path CacheFolder(const std::filesystem::path& cache_dir,
                                           const std::string& robot_hash,
                                           const ReachabilityOptions& options,
                                           const std::vector<std::string>& effector_points);

  ReachabilityMaps(ReachabilityMaps&&) = default;
  ReachabilityMaps& operator=(ReachabilityMaps&&) = default;
  ~ReachabilityMaps();

  int num_effectors() const { return static_cast<int>(effectors_.size()); }
  const std::string& effector(int e) const;  // as given to Build; Error when out of range
  const ReachabilityOptions& options() const { return options_; }
  // True when the maps came from the cache (LoadOrBuild) rather than from sampling.
  bool loaded_from_cache() const { return loaded_from_cache_; }

  // True when p_RE (root frame) lies within options().tolerance_m of the centre of an occupied
  // leaf of effector e's map. Non-finite positions are not reachable.
  bool Reachable(int e, const Eigen::Vector3d& p_RE) const;

  const octomap::OcTree& tree(int e) const;

  // Writes effector e's map as an OctoMap binary (.bt) file (readable by
  // octomap::OcTree::readBinary and octovis). Atomic (temporary name + rename); throws Error
  // naming the path when it cannot be written.
  void WriteBt(int e, const std::filesystem::path& path) const;

 private:
  ReachabilityMaps() = default;

  ReachabilityOptions options_;
  std::vector<std::string> effectors_;
  std::vector<std::unique_ptr<octomap::OcTree>> trees_;
  bool loaded_from_cache_ = false;
};

}  // namespace ikeer::filters
