#include "filters/reachability_map.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>
#include <tuple>

#include "filters/octree_key.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/hash.h"
#include "io/json_file.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::filters {
namespace {

namespace fs = std::filesystem;
using retarget::RobotModel;

// Bumped whenever the sampling or the file layout changes, so old caches are not reused.
constexpr const char* kCacheFormat = "ikeer-reachability-v1";
constexpr const char* kManifestName = "manifest.json";

std::string Describe(const retarget::RobotDescription& robot) {
  return "robot '" + robot.name + "' (" + robot.yaml_path.string() + ")";
}

void CheckOptions(const ReachabilityOptions& o) {
  Check(o.samples >= 1, "reachability: samples must be >= 1, got " + std::to_string(o.samples));
  Check(std::isfinite(o.resolution_m) && o.resolution_m > 0.0,
        "reachability: resolution_m must be positive and finite");
  Check(std::isfinite(o.tolerance_m) && o.tolerance_m >= 0.0,
        "reachability: tolerance_m must be >= 0 and finite");
}

// Point names become file names: keep them to a portable set.
void CheckFileSafe(const std::string& name) {
  Check(!name.empty() && name != "." && name != ".." &&
            std::all_of(name.begin(), name.end(),
                        [](char c) {
                          return std::isalnum(static_cast<unsigned char>(c)) || c == '_' ||
                                 c == '-' || c == '.';
                        }),
        "reachability: effector name '" + name +
            "' cannot be a file name (use letters, digits, '_', '-', '.')");
}

// Where an effector sits on the model: a named point or a link's origin.
struct EffectorRef {
  int point = -1;  // model point index, or -1
  int frame = -1;  // model frame index when not a point
  int body = 0;
};

EffectorRef ResolveEffector(const retarget::RobotDescription& robot, const std::string& name) {
  const RobotModel& model = robot.model;
  EffectorRef ref;
  if (model.HasPoint(name)) {
    ref.point = model.PointIndex(name);
    ref.body = model.point(ref.point).body;
  } else if (model.HasFrame(name)) {
    ref.frame = model.FrameIndex(name);
    ref.body = model.frame(ref.frame).body;
  } else {
    throw Error("reachability: effector '" + name + "' is neither a point of " +
                robot.yaml_path.string() + " nor a link of " + robot.urdf_path.string());
  }
  return ref;
}

// Uniform double in [0, 1) from the top 53 bits: the same numbers on every standard library
// (std::uniform_real_distribution's algorithm is implementation-defined).
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::unique_ptr<octomap::OcTree> SampleOneMap(const RobotModel& model, const EffectorRef& ref,
                                              const std::string& name,
                                              const ReachabilityOptions& options) {
  // The joints between the root and the effector's body, with their sampling ranges.
  struct ChainJoint {
    int q = 0;
    double lo = 0.0;
    double span = 0.0;
  };
  std::vector<ChainJoint> chain;
  for (int b = ref.body; b > 0; b = model.body(b).parent) {
    const RobotModel::Joint& j = model.joint(model.body(b).q_index);
    double lo = j.lower;
    double hi = j.upper;
    if (!std::isfinite(lo) || !std::isfinite(hi)) {  // continuous: one full turn
      lo = -M_PI;
      hi = M_PI;
    }
    chain.push_back({model.body(b).q_index, lo, hi - lo});
  }
  std::reverse(chain.begin(), chain.end());  // root first: the draw order is documented

  // One stream per effector, seeded by (seed, name): a map does not depend on which other
  // effectors are built with it. std::seed_seq's algorithm is fixed by the standard.
  const uint64_t name_hash = io::StableHash64(name);
  std::seed_seq seq{static_cast<uint32_t>(options.seed), static_cast<uint32_t>(options.seed >> 32),
                    static_cast<uint32_t>(name_hash), static_cast<uint32_t>(name_hash >> 32)};
  std::mt19937_64 rng(seq);

  auto tree = std::make_unique<octomap::OcTree>(options.resolution_m);
  retarget::RobotData<double> data(model);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
  const Eigen::Vector3d p_WR = Eigen::Vector3d::Zero();  // W = R: positions come out in R
  const Eigen::Matrix3d R_WR = Eigen::Matrix3d::Identity();
  std::vector<octomap::OcTreeKey> keys;
  keys.reserve(static_cast<size_t>(std::min<int64_t>(options.samples, 1 << 22)));
  for (int64_t s = 0; s < options.samples; ++s) {
    for (const ChainJoint& c : chain) q(c.q) = c.lo + c.span * Uniform01(rng);
    retarget::ForwardKinematics(model, p_WR, R_WR, q, &data);
    const Eigen::Vector3d p_RE =
        ref.point >= 0 ? data.p_WP[ref.point] : retarget::FramePose(model, data, ref.frame).p;
    octomap::OcTreeKey key;
    if (OctreeKeyChecked(*tree, p_RE.x(), p_RE.y(), p_RE.z(), &key)) keys.push_back(key);
  }
  // Insert each leaf once, in a fixed order: the tree (and its .bt bytes) depend only on the
  // set of leaves hit.
  std::sort(keys.begin(), keys.end(), [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
    return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
  });
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  for (const octomap::OcTreeKey& key : keys) tree->updateNode(key, true, /*lazy_eval=*/true);
  tree->updateInnerOccupancy();
  tree->toMaxLikelihood();
  tree->prune();
  return tree;
}

std::string BtBytes(const octomap::OcTree& tree) {
  std::ostringstream out(std::ios::binary);
  Check(tree.writeBinaryConst(out), "reachability: octomap could not serialise a map");
  return out.str();
}

std::string ReadFileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Warn(const std::string& message) { std::cerr << "ikeer: warning: " << message << "\n"; }

// Parses .bt bytes; null when octomap rejects them or the resolution is not the expected one.
std::unique_ptr<octomap::OcTree> ReadTree(const std::string& bytes, double resolution) {
  std::istringstream in(bytes, std::ios::binary);
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  if (!tree->readBinary(in)) return nullptr;
  if (std::abs(tree->getResolution() - resolution) > 1e-12) return nullptr;
  return tree;
}

}  // namespace

ReachabilityMaps::~ReachabilityMaps() = default;

ReachabilityMaps ReachabilityMaps::Build(const retarget::RobotDescription& robot,
                                         const std::vector<std::string>& effector_points,
                                         const ReachabilityOptions& options) {
  CheckOptions(options);
  Check(!effector_points.empty(), "reachability: no effectors given for " + Describe(robot));
  std::vector<EffectorRef> refs;
  for (size_t i = 0; i < effector_points.size(); ++i) {
    CheckFileSafe(effector_points[i]);
    for (size_t j = 0; j < i; ++j) {
      Check(effector_points[j] != effector_points[i],
            "reachability: effector '" + effector_points[i] + "' is listed twice");
    }
    refs.push_back(ResolveEffector(robot, effector_points[i]));
  }
  ReachabilityMaps maps;
  maps.options_ = options;
  maps.effectors_ = effector_points;
  maps.trees_.resize(refs.size());
  // Effectors are independent streams: build them in parallel (at most one thread each).
  std::vector<std::thread> threads;
  std::vector<std::string> errors(refs.size());
  for (size_t e = 0; e < refs.size(); ++e) {
    threads.emplace_back([&, e] {
      try {
        maps.trees_[e] = SampleOneMap(robot.model, refs[e], effector_points[e], options);
      } catch (const std::exception& ex) {
        errors[e] = ex.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::string& error : errors) Check(error.empty(), error);
  return maps;
}

std::string ReachabilityMaps::CacheKey(const std::string& robot_hash,
                                       const ReachabilityOptions& options,
                                       const std::vector<std::string>& effector_points) {
  // tolerance_m only changes queries, not the maps, so it is not part of the key.
  char resolution[64];
  std::snprintf(resolution, sizeof(resolution), "%.17g", options.resolution_m);
  std::string text = std::string(kCacheFormat) + "\nrobot " + robot_hash + "\nsamples " +
                     std::to_string(options.samples) + "\nresolution " + resolution + "\nseed " +
                     std::to_string(options.seed) + "\n";
  for (const std::string& p : effector_points) text += "effector " + p + "\n";
  return io::Sha256Hex(text).substr(0, 16);
}

fs::path ReachabilityMaps::CacheFolder(const fs::path& cache_dir, const std::string& robot_hash,
                                       const ReachabilityOptions& options,
                                       const std::vector<std::string>& effector_points) {
  return cache_dir / "reachability" / CacheKey(robot_hash, options, effector_points);
}

std::shared_ptr<const ReachabilityMaps> ReachabilityMaps::LoadOrBuild(
    const retarget::RobotDescription& robot, const std::string& robot_hash,
    const std::vector<std::string>& effector_points, const ReachabilityOptions& options,
    const fs::path& cache_dir) {
  CheckOptions(options);
  if (cache_dir.empty() || robot_hash.empty()) {
    // No cache (a test, a tool without a run folder) or no way to key one.
    return std::make_shared<const ReachabilityMaps>(Build(robot, effector_points, options));
  }
  const std::string key = CacheKey(robot_hash, options, effector_points);
  const fs::path folder = cache_dir / "reachability" / key;

  // One entry per cache folder: the first caller loads or builds, the others wait on its mutex
  // and share the result for as long as anyone holds it.
  struct Entry {
    std::mutex mutex;
    std::weak_ptr<const ReachabilityMaps> maps;
  };
  static std::mutex registry_mutex;
  static std::map<std::string, std::shared_ptr<Entry>> registry;
  std::shared_ptr<Entry> entry;
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    std::shared_ptr<Entry>& slot = registry[fs::absolute(folder).lexically_normal().string()];
    if (!slot) slot = std::make_shared<Entry>();
    entry = slot;
  }
  std::lock_guard<std::mutex> lock(entry->mutex);
  if (std::shared_ptr<const ReachabilityMaps> shared = entry->maps.lock()) {
    // The options may differ in tolerance_m (not part of the key): give the caller its own.
    if (shared->options().tolerance_m == options.tolerance_m) return shared;
  }

  std::shared_ptr<ReachabilityMaps> maps;
  // ---- load ----
  // A set is intact when manifest.json names this key and every .bt file has the SHA-256 it
  // records. The manifest is written last, so a folder whose writer died half-way has none and
  // is simply rebuilt; a present but damaged set is rebuilt with a warning.
  const fs::path manifest_path = folder / kManifestName;
  std::error_code ec;
  if (fs::exists(manifest_path, ec)) {
    std::string problem;
    try {
      const nlohmann::json manifest = io::ReadJsonFile(manifest_path);
      Check(manifest.value("format", "") == kCacheFormat && manifest.value("key", "") == key,
            "manifest is for another format or key");
      const nlohmann::json& files = manifest.at("effectors");
      Check(files.is_array() && files.size() == effector_points.size(),
            "manifest lists other effectors");
      std::shared_ptr<ReachabilityMaps> loaded(new ReachabilityMaps());
      loaded->options_ = options;
      loaded->effectors_ = effector_points;
      loaded->loaded_from_cache_ = true;
      for (size_t e = 0; e < effector_points.size(); ++e) {
        Check(files[e].at("name").get<std::string>() == effector_points[e],
              "manifest lists other effectors");
        const fs::path bt = folder / (effector_points[e] + ".bt");
        const std::string bytes = ReadFileBytes(bt);
        Check(!bytes.empty() && io::Sha256Hex(bytes) == files[e].at("sha256").get<std::string>(),
              bt.string() + " is missing or damaged (SHA-256 differs from the manifest)");
        std::unique_ptr<octomap::OcTree> tree = ReadTree(bytes, options.resolution_m);
        Check(tree != nullptr, bt.string() + " is not an OctoMap binary of resolution " +
                                   std::to_string(options.resolution_m));
        loaded->trees_.push_back(std::move(tree));
      }
      maps = std::move(loaded);
    } catch (const std::exception& ex) {
      Warn("reachability cache " + folder.string() + " unreadable, rebuilding: " + ex.what());
    }
  }

  // ---- build and write ----
  if (!maps) {
    maps = std::make_shared<ReachabilityMaps>(Build(robot, effector_points, options));
    try {
      fs::create_directories(folder);
      nlohmann::json files = nlohmann::json::array();
      for (int e = 0; e < maps->num_effectors(); ++e) {
        const std::string bytes = BtBytes(maps->tree(e));
        io::WriteFileAtomically(folder / (effector_points[e] + ".bt"), bytes);
        files.push_back({{"name", effector_points[e]}, {"sha256", io::Sha256Hex(bytes)}});
      }
      char resolution[64];
      std::snprintf(resolution, sizeof(resolution), "%.17g", options.resolution_m);
      const nlohmann::json manifest = {{"format", kCacheFormat},     {"key", key},
                                       {"robot", robot.name},        {"robot_hash", robot_hash},
                                       {"samples", options.samples}, {"resolution_m", resolution},
                                       {"seed", options.seed},       {"effectors", files}};
      io::WriteFileAtomically(manifest_path,
                              manifest.dump(2) + "\n");  // last: marks the set complete
    } catch (const std::exception& ex) {
      Warn("reachability cache " + folder.string() + " not written: " + ex.what());
    }
  }
  entry->maps = maps;
  return maps;
}

const std::string& ReachabilityMaps::effector(int e) const {
  Check(e >= 0 && e < num_effectors(), "reachability: effector index " + std::to_string(e) +
                                           " out of range [0, " + std::to_string(num_effectors()) +
                                           ")");
  return effectors_[static_cast<size_t>(e)];
}

const octomap::OcTree& ReachabilityMaps::tree(int e) const {
  effector(e);  // range check
  return *trees_[static_cast<size_t>(e)];
}

bool ReachabilityMaps::Reachable(int e, const Eigen::Vector3d& p_RE) const {
  const octomap::OcTree& t = tree(e);
  if (!p_RE.allFinite()) return false;
  // Fast path: the point's own leaf (within half a diagonal, so within any tolerance >= that).
  const double tol = options_.tolerance_m;
  octomap::OcTreeKey own;
  if (tol >= 0.5 * std::sqrt(3.0) * t.getResolution() &&
      OctreeKeyChecked(t, p_RE.x(), p_RE.y(), p_RE.z(), &own)) {
    const octomap::OcTreeNode* node = t.search(own);
    if (node != nullptr && t.isNodeOccupied(node)) return true;
  }
  octomap::OcTreeKey lo;
  octomap::OcTreeKey hi;
  if (!OctreeKeyChecked(t, p_RE.x() - tol, p_RE.y() - tol, p_RE.z() - tol, &lo) ||
      !OctreeKeyChecked(t, p_RE.x() + tol, p_RE.y() + tol, p_RE.z() + tol, &hi)) {
    return false;  // outside the octree's range (hundreds of metres): nothing is reachable
  }
  const double tol2 = tol * tol;
  octomap::OcTreeKey k;
  for (unsigned x = lo[0]; x <= hi[0]; ++x) {
    for (unsigned y = lo[1]; y <= hi[1]; ++y) {
      for (unsigned z = lo[2]; z <= hi[2]; ++z) {
        k[0] = static_cast<octomap::key_type>(x);
        k[1] = static_cast<octomap::key_type>(y);
        k[2] = static_cast<octomap::key_type>(z);
        const octomap::point3d c = t.keyToCoord(k);
        const double dx = c.x() - p_RE.x();
        const double dy = c.y() - p_RE.y();
        const double dz = c.z() - p_RE.z();
        if (dx * dx + dy * dy + dz * dz > tol2) continue;
        const octomap::OcTreeNode* node = t.search(k);
        if (node != nullptr && t.isNodeOccupied(node)) return true;
      }
    }
  }
  return false;
}

void ReachabilityMaps::WriteBt(int e, const fs::path& path) const {
  const std::string bytes = BtBytes(tree(e));
  try {
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
  } catch (const std::exception& ex) {
    throw Error(path.string() + ": cannot create the folder: " + ex.what());
  }
  io::WriteFileAtomically(path, bytes);
}

}  // namespace ikeer::filters
