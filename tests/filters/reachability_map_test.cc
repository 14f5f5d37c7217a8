// Reachability maps of the G1's hands, against independent oracles: the robot's own FK at random
// configurations that are not in the sample set (dense enough), the arm's length summed from
// the URDF's joint origins by urdfdom (nothing beyond it), a brute-force scan of the octree's
// leaves (the tolerance query), and byte comparisons of the cache files.
#include "filters/reachability_map.h"

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::filters {
namespace {

namespace fs = std::filesystem;
using retarget::RobotDescription;

const std::vector<std::string> kHands = {"left_hand_center", "right_hand_center"};

const RobotDescription& G1() {
  static const RobotDescription g1 = retarget::LoadRobotDescription(
      testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml");
  return g1;
}

// Small, fast maps for the tests that are not about density.
ReachabilityOptions SmallOptions() {
  ReachabilityOptions o;
  o.samples = 20000;
  o.resolution_m = 0.04;
  o.tolerance_m = 0.05;
  return o;
}

std::string BtBytes(const ReachabilityMaps& maps, int e, const fs::path& dir) {
  const fs::path path = dir / (maps.effector(e) + ".bt");
  maps.WriteBt(e, path);
  return testing::ReadTextFile(path);
}

// Upper bound on |p_RE| for a point of `link` at p_LP: the sum of the URDF joint origins'
// lengths from the root link down to `link`, plus |p_LP| (triangle inequality; rotations do
// not change lengths). Read with urdfdom, independently of RobotModel.
double ArmLengthBound(const std::string& link, const Eigen::Vector3d& p_LP) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(G1().urdf_path.string());
  EXPECT_TRUE(urdf != nullptr);
  double sum = p_LP.norm();
  urdf::LinkConstSharedPtr l = urdf->getLink(link);
  EXPECT_TRUE(l != nullptr) << link;
  while (l && l->parent_joint) {
    const urdf::Vector3& o = l->parent_joint->parent_to_joint_origin_transform.position;
    sum += std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z);
    l = l->getParent();
  }
  EXPECT_EQ(l->name, G1().root_link);
  return sum;
}

const retarget::NamedPoint& PointOf(const std::string& name) {
  for (const retarget::NamedPoint& p : G1().points) {
    if (p.name == name) return p;
  }
  throw Error("no point " + name);
}

// Random whole-body configuration within the URDF limits and a random root pose, from a
// generator that shares nothing with the map's sampler; the effector (a named point or a link's
// origin) in the root frame.
class RandomPoses {
 public:
  explicit RandomPoses(uint64_t seed) : rng_(seed), data_(G1().model) {}

  Eigen::Vector3d Next(const std::string& effector) {
    const retarget::RobotModel& model = G1().model;
    Eigen::VectorXd q(model.num_q());
    for (int i = 0; i < model.num_q(); ++i) {
      std::uniform_real_distribution<double> u(model.joint(i).lower, model.joint(i).upper);
      q(i) = u(rng_);
    }
    std::normal_distribution<double> n(0.0, 1.0);
    const Eigen::Vector3d p_WR(n(rng_), n(rng_), 1.0 + n(rng_));
    const Eigen::Matrix3d R_WR =
        Eigen::Quaterniond(n(rng_), n(rng_), n(rng_), n(rng_)).normalized().toRotationMatrix();
    retarget::ForwardKinematics(model, p_WR, R_WR, q, &data_);
    const Eigen::Vector3d p_WE =
        model.HasPoint(effector) ? data_.p_WP[model.PointIndex(effector)]
                                 : retarget::FramePose(model, data_, model.FrameIndex(effector)).p;
    return R_WR.transpose() * (p_WE - p_WR);
  }

 private:
  std::mt19937_64 rng_;
  retarget::RobotData<double> data_;
};

// The hand centres (robot.yaml points) and the wrist yaw links the keypoint map's wrists track.
class DefaultsTest : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(DefaultsTest, CoverTheRobotsOwnFk) {
  const std::vector<std::string>& effectors = GetParam();
  const ReachabilityOptions defaults;
  const auto t0 = std::chrono::steady_clock::now();
  const ReachabilityMaps maps = ReachabilityMaps::Build(G1(), effectors, defaults);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s + %s: %lld samples each, %.3f m leaves, built in %.2f s\n", effectors[0].c_str(),
              effectors[1].c_str(), static_cast<long long>(defaults.samples), defaults.resolution_m,
              seconds);
  ASSERT_EQ(maps.num_effectors(), 2);
  RandomPoses poses(20240611);  // not the map's seed or sampler
  const int n = 4000;
  for (int e = 0; e < 2; ++e) {
    int reachable = 0;
    for (int i = 0; i < n; ++i) reachable += maps.Reachable(e, poses.Next(effectors[e])) ? 1 : 0;
    const double fraction = static_cast<double>(reachable) / n;
    std::printf("%s: %zu leaves, FK positions reachable %.4f\n", effectors[e].c_str(),
                maps.tree(e).getNumLeafNodes(), fraction);
    EXPECT_GE(fraction, 0.99) << effectors[e];
  }
}

INSTANTIATE_TEST_SUITE_P(
    G1, DefaultsTest,
    ::testing::Values(std::vector<std::string>{"left_hand_center", "right_hand_center"},
                      std::vector<std::string>{"left_wrist_yaw_link", "right_wrist_yaw_link"}));

TEST(ReachabilityMapTest, NothingBeyondTheArmsLength) {
  const ReachabilityOptions o = SmallOptions();
  const ReachabilityMaps maps = ReachabilityMaps::Build(G1(), kHands, o);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int e = 0; e < 2; ++e) {
    const retarget::NamedPoint& p = PointOf(kHands[e]);
    const double bound = ArmLengthBound(p.link, p.p_LP);
    std::printf("%s: arm length bound %.3f m\n", kHands[e].c_str(), bound);
    EXPECT_GT(bound, 0.4);
    EXPECT_LT(bound, 1.5);
    // Every occupied leaf's cube lies (at least partly) within the bound.
    const octomap::OcTree& tree = maps.tree(e);
    size_t occupied = 0;
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      ++occupied;
      const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
      EXPECT_LE(c.norm(), bound + it.getSize() * std::sqrt(3.0) / 2 + 1e-9);
    }
    EXPECT_GT(occupied, 100u);
    // Points on spheres beyond bound + tolerance + a leaf's half diagonal are never reachable.
    const double r_min = bound + o.tolerance_m + o.resolution_m * std::sqrt(3.0) / 2;
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const double r = r_min * (1.0 + 0.001 + 0.5 * (i % 10) / 10.0);
      EXPECT_FALSE(maps.Reachable(e, r * dir)) << (r * dir).transpose();
    }
  }
}

// Reachable() == "some occupied max-depth leaf centre within tolerance", found by scanning every
// leaf of the tree (pruned leaves expanded to their max-depth children).
TEST(ReachabilityMapTest, ToleranceQueryMatchesBruteForce) {
  ReachabilityOptions o = SmallOptions();
  o.samples = 3000;
  o.resolution_m = 0.05;
  o.tolerance_m = 0.07;
  const ReachabilityMaps maps = ReachabilityMaps::Build(G1(), {"left_hand_center"}, o);
  const octomap::OcTree& tree = maps.tree(0);
  std::vector<Eigen::Vector3d> centres;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int cells = static_cast<int>(std::lround(it.getSize() / o.resolution_m));
    const Eigen::Vector3d lo = Eigen::Vector3d(it.getX(), it.getY(), it.getZ()) -
                               Eigen::Vector3d::Constant(it.getSize() / 2);
    for (int i = 0; i < cells; ++i) {
      for (int j = 0; j < cells; ++j) {
        for (int k = 0; k < cells; ++k) {
          centres.push_back(lo + o.resolution_m * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
        }
      }
    }
  }
  ASSERT_GT(centres.size(), 50u);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  int yes = 0;
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = 1e9;
    for (const Eigen::Vector3d& c : centres) best = std::min(best, (c - p).norm());
    // Skip points too close to the tolerance sphere's edge for the float keys to decide.
    if (std::abs(best - o.tolerance_m) < 1e-6) continue;
    ++checked;
    const bool expected = best <= o.tolerance_m;
    yes += expected ? 1 : 0;
    EXPECT_EQ(maps.Reachable(0, p), expected) << p.transpose() << " nearest " << best;
  }
  std::printf("%d of %d random points reachable\n", yes, checked);
  EXPECT_GT(yes, 100);  // both answers are exercised
  EXPECT_LT(yes, checked - 100);
  EXPECT_FALSE(maps.Reachable(0, Eigen::Vector3d(NAN, 0, 0)));
  EXPECT_FALSE(maps.Reachable(0, Eigen::Vector3d(1e9, 0, 0)));  // outside the octree's range
}

TEST(ReachabilityMapTest, SameOptionsSameBytes) {
  testing::ScratchDir scratch("reach_bytes");
  const ReachabilityOptions o = SmallOptions();
  const ReachabilityMaps a = ReachabilityMaps::Build(G1(), kHands, o);
  const ReachabilityMaps b = ReachabilityMaps::Build(G1(), kHands, o);
  // A map does not depend on the other effectors built with it.
  const ReachabilityMaps right_only = ReachabilityMaps::Build(G1(), {"right_hand_center"}, o);
  ReachabilityOptions other_seed = o;
  other_seed.seed = 2;
  const ReachabilityMaps c = ReachabilityMaps::Build(G1(), kHands, other_seed);
  for (int e = 0; e < 2; ++e) {
    const std::string bytes = BtBytes(a, e, scratch / "a");
    EXPECT_GT(bytes.size(), 100u);
    EXPECT_EQ(bytes, BtBytes(b, e, scratch / "b"));
    EXPECT_NE(bytes, BtBytes(c, e, scratch / "c"));
  }
  EXPECT_EQ(BtBytes(a, 1, scratch / "a"), BtBytes(right_only, 0, scratch / "r"));
  // The two hands are mirror images (the G1 is left-right symmetric): y -> -y maps one map's
  // leaf count onto the other's up to sampling noise.
  const double l = static_cast<double>(a.tree(0).getNumLeafNodes());
  const double r = static_cast<double>(a.tree(1).getNumLeafNodes());
  EXPECT_NEAR(l / r, 1.0, 0.1);
}

TEST(ReachabilityMapTest, WrittenBtLoadsWithOctomap) {
  testing::ScratchDir scratch("reach_bt");
  const ReachabilityOptions o = SmallOptions();
  const ReachabilityMaps maps = ReachabilityMaps::Build(G1(), kHands, o);
  const fs::path path = scratch / "sub/left.bt";
  maps.WriteBt(0, path);
  octomap::OcTree loaded(0.1);
  ASSERT_TRUE(loaded.readBinary(path.string()));
  EXPECT_DOUBLE_EQ(loaded.getResolution(), o.resolution_m);
  EXPECT_EQ(loaded.getNumLeafNodes(), maps.tree(0).getNumLeafNodes());
  // No temporaries are left beside the file.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(scratch / "sub")) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "left.bt");
  }
  EXPECT_EQ(files, 1);
}

TEST(ReachabilityMapTest, LinkOriginsAreEffectorsToo) {
  // The keypoint map tracks the wrist yaw links' origins, not robot.yaml points.
  const ReachabilityOptions o = SmallOptions();
  const ReachabilityMaps maps = ReachabilityMaps::Build(G1(), {"left_wrist_yaw_link"}, o);
  const retarget::RobotModel& model = G1().model;
  retarget::RobotData<double> data(model);
  retarget::ForwardKinematics(model, Eigen::Vector3d::Zero().eval(),
                              Eigen::Matrix3d::Identity().eval(),
                              Eigen::VectorXd::Zero(model.num_q()).eval(), &data);
  const Eigen::Vector3d p_RW =
      retarget::FramePose(model, data, model.FrameIndex("left_wrist_yaw_link")).p;
  EXPECT_TRUE(maps.Reachable(0, p_RW));  // the zero pose is within the limits
  EXPECT_FALSE(maps.Reachable(0, Eigen::Vector3d(p_RW.x(), -p_RW.y() - 0.5, p_RW.z())));
}

TEST(ReachabilityMapTest, BadInputsNameTheCulprit) {
  ReachabilityOptions o = SmallOptions();
  try {
    ReachabilityMaps::Build(G1(), {"left_hand_centre"}, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("left_hand_centre"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("robot.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReachabilityMaps::Build(G1(), {}, o), Error);
  EXPECT_THROW(ReachabilityMaps::Build(G1(), {"left_hand_center", "left_hand_center"}, o), Error);
  o.samples = 0;
  EXPECT_THROW(ReachabilityMaps::Build(G1(), kHands, o), Error);
  o = SmallOptions();
  o.resolution_m = 0;
  EXPECT_THROW(ReachabilityMaps::Build(G1(), kHands, o), Error);
  const ReachabilityMaps maps = ReachabilityMaps::Build(G1(), kHands, SmallOptions());
  EXPECT_THROW(maps.Reachable(2, Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(maps.effector(-1), Error);
}

TEST(ReachabilityMapTest, CacheKeyFollowsRobotOptionsAndPoints) {
  const ReachabilityOptions o = SmallOptions();
  const std::string key = ReachabilityMaps::CacheKey("abc", o, kHands);
  EXPECT_EQ(key.size(), 16u);
  EXPECT_EQ(key, ReachabilityMaps::CacheKey("abc", o, kHands));
  std::set<std::string> keys = {key};
  keys.insert(ReachabilityMaps::CacheKey("abd", o, kHands));
  keys.insert(ReachabilityMaps::CacheKey("abc", o, {"left_hand_center"}));
  keys.insert(ReachabilityMaps::CacheKey("abc", o, {kHands[1], kHands[0]}));
  ReachabilityOptions v = o;
  v.samples += 1;
  keys.insert(ReachabilityMaps::CacheKey("abc", v, kHands));
  v = o;
  v.resolution_m *= 1.0000001;
  keys.insert(ReachabilityMaps::CacheKey("abc", v, kHands));
  v = o;
  v.seed = 99;
  keys.insert(ReachabilityMaps::CacheKey("abc", v, kHands));
  EXPECT_EQ(keys.size(), 7u);
  // The tolerance only changes queries: the same maps serve it.
  v = o;
  v.tolerance_m = 0.5;
  EXPECT_EQ(ReachabilityMaps::CacheKey("abc", v, kHands), key);
  EXPECT_EQ(ReachabilityMaps::CacheFolder("/c", "abc", o, kHands),
            fs::path("/c/reachability") / key);
}

TEST(ReachabilityMapTest, CacheRoundTrip) {
  testing::ScratchDir scratch("reach_cache");
  const ReachabilityOptions o = SmallOptions();
  const fs::path folder = ReachabilityMaps::CacheFolder(scratch.path(), "hash1", o, kHands);
  std::string bytes0;
  {
    const auto built = ReachabilityMaps::LoadOrBuild(G1(), "hash1", kHands, o, scratch.path());
    EXPECT_FALSE(built->loaded_from_cache());
    ASSERT_TRUE(fs::exists(folder / "left_hand_center.bt"));
    ASSERT_TRUE(fs::exists(folder / "right_hand_center.bt"));
    bytes0 = testing::ReadTextFile(folder / "left_hand_center.bt");
    // The files are exactly what Build + WriteBt give.
    const ReachabilityMaps direct = ReachabilityMaps::Build(G1(), kHands, o);
    EXPECT_EQ(bytes0, BtBytes(direct, 0, scratch / "direct"));
    // While held, another caller shares the same object.
    const auto again = ReachabilityMaps::LoadOrBuild(G1(), "hash1", kHands, o, scratch.path());
    EXPECT_EQ(again.get(), built.get());
  }
  const auto loaded = ReachabilityMaps::LoadOrBuild(G1(), "hash1", kHands, o, scratch.path());
  EXPECT_TRUE(loaded->loaded_from_cache());
  EXPECT_EQ(loaded->effector(1), "right_hand_center");
  EXPECT_EQ(BtBytes(*loaded, 0, scratch / "reloaded"), bytes0);
  const ReachabilityMaps direct = ReachabilityMaps::Build(G1(), kHands, o);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    for (int e = 0; e < 2; ++e) EXPECT_EQ(loaded->Reachable(e, p), direct.Reachable(e, p));
  }
  // Another robot hash: another folder, built anew.
  const auto other = ReachabilityMaps::LoadOrBuild(G1(), "hash2", kHands, o, scratch.path());
  EXPECT_FALSE(other->loaded_from_cache());
  EXPECT_TRUE(fs::exists(ReachabilityMaps::CacheFolder(scratch.path(), "hash2", o, kHands) /
                         "left_hand_center.bt"));
  // No temporaries left behind.
  for (const auto& entry : fs::recursive_directory_iterator(scratch.path() / "reachability")) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST(ReachabilityMapTest, ConcurrentCallersShareOneBuild) {
  testing::ScratchDir scratch("reach_threads");
  const ReachabilityOptions o = SmallOptions();
  std::vector<std::shared_ptr<const ReachabilityMaps>> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back(
        [&, t] { got[t] = ReachabilityMaps::LoadOrBuild(G1(), "h", kHands, o, scratch.path()); });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 1; t < 4; ++t) EXPECT_EQ(got[t].get(), got[0].get());
  EXPECT_FALSE(got[0]->loaded_from_cache());
}

TEST(ReachabilityMapTest, CorruptCacheIsRebuiltWithAWarning) {
  testing::ScratchDir scratch("reach_corrupt");
  const ReachabilityOptions o = SmallOptions();
  const fs::path folder = ReachabilityMaps::CacheFolder(scratch.path(), "h", o, kHands);
  std::string good;
  {
    const auto built = ReachabilityMaps::LoadOrBuild(G1(), "h", kHands, o, scratch.path());
    good = testing::ReadTextFile(folder / "right_hand_center.bt");
  }
  const std::vector<std::string> damages = {
      "garbage",                                 // not an octree at all
      good.substr(0, good.size() / 2),           // truncated
      good.substr(0, good.size() - 1) + "\x55",  // one byte changed
  };
  for (const std::string& damaged : damages) {
    testing::WriteTextFile(folder / "right_hand_center.bt", damaged);
    ::testing::internal::CaptureStderr();
    const auto maps = ReachabilityMaps::LoadOrBuild(G1(), "h", kHands, o, scratch.path());
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_FALSE(maps->loaded_from_cache());
    EXPECT_NE(err.find("warning"), std::string::npos) << err;
    EXPECT_NE(err.find("right_hand_center.bt"), std::string::npos) << err;
    EXPECT_EQ(testing::ReadTextFile(folder / "right_hand_center.bt"), good);  // rewritten
  }
  // A folder without its manifest (a writer that died before finishing) is rebuilt quietly.
  fs::remove(folder / "manifest.json");
  ::testing::internal::CaptureStderr();
  const auto maps = ReachabilityMaps::LoadOrBuild(G1(), "h", kHands, o, scratch.path());
  // (Debian's liboctomap prints progress lines such as " done." itself; no warning of ours.)
  EXPECT_EQ(::testing::internal::GetCapturedStderr().find("warning"), std::string::npos);
  EXPECT_FALSE(maps->loaded_from_cache());
  EXPECT_TRUE(fs::exists(folder / "manifest.json"));
}

TEST(ReachabilityMapTest, NoCacheDirOrHashBuildsWithoutFiles) {
  testing::ScratchDir scratch("reach_nocache");
  const ReachabilityOptions o = SmallOptions();
  const auto a = ReachabilityMaps::LoadOrBuild(G1(), "", kHands, o, scratch.path());
  const auto b = ReachabilityMaps::LoadOrBuild(G1(), "h", kHands, o, "");
  EXPECT_FALSE(a->loaded_from_cache());
  EXPECT_FALSE(b->loaded_from_cache());
  EXPECT_FALSE(fs::exists(scratch / "reachability"));
}

}  // namespace
}  // namespace ikeer::filters
