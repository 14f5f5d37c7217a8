// The capture-space scene (filters/ground_scene.h) and the `human_plausibility` checks measured
// against it. Oracles: the geometry the test builds (box faces on the voxel grid, heights worked
// out by hand), a brute-force column walk over the boxes themselves (no octomap) for random
// points, octomap's own reader for the written files, and a standing demo sequence moved onto /
// beside a raised platform (its feet are on its floor in every frame, demo_corpus.h).
#include "filters/ground_scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "common/run_fixture.h"
#include "common/stage_harness.h"
#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "io/error.h"
#include "retarget/human_fk.h"
#include "retarget/smplx_body_model.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::filters {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::StageResult;
using ::testing::HasSubstr;

constexpr double kRes = 0.05;

Eigen::AlignedBox3d Box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

// A 4 m × 4 m floor slab with its top at z = 0 and a 1 m × 1 m platform 0.3 m high on it, all
// faces on the 5 cm grid.
std::vector<Eigen::AlignedBox3d> FloorAndPlatform() {
  return {Box(-2, -2, -0.2, 2, 2, 0), Box(0.5, -0.5, 0, 1.5, 0.5, 0.3)};
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

TEST(GroundScene, HeightsOverAHandBuiltFloorAndPlatform) {
  const GroundScene s = GroundScene::FromBoxes(FloorAndPlatform(), kRes);
  EXPECT_FALSE(s.is_flat_floor());
  EXPECT_DOUBLE_EQ(s.resolution_m(), kRes);
  auto h = [&](double x, double y, double z) { return s.GroundHeightBelow({x, y, z}); };
  EXPECT_NEAR(*h(0, 0, 1.0), 0.0, 1e-9);        // above the floor
  EXPECT_NEAR(*h(-1.9, 1.9, 0.01), 0.0, 1e-9);  // near a corner, just above
  EXPECT_NEAR(*h(1.0, 0, 1.0), 0.3, 1e-9);      // above the platform
  EXPECT_NEAR(*h(1.0, 0, 0.3), 0.3, 1e-9);      // on the platform's top face
  EXPECT_NEAR(*h(1.49, 0.49, 2.0), 0.3, 1e-9);  // inside its edge
  EXPECT_NEAR(*h(1.51, 0, 2.0), 0.0, 1e-9);     // just past it
  // Inside a solid: the top of the column it is in, so the depth is the height difference.
  EXPECT_NEAR(*h(1.0, 0, 0.1), 0.3, 1e-9);
  EXPECT_NEAR(*h(1.0, 0, -0.15), 0.3, 1e-9);  // in the floor under the platform: one column
  EXPECT_NEAR(*h(0, 0, -0.1), 0.0, 1e-9);
  // Nothing below: under the slab, beside it, or beyond the query range.
  EXPECT_FALSE(h(0, 0, -0.5).has_value());
  EXPECT_FALSE(h(3.0, 0, 1.0).has_value());
  EXPECT_FALSE(h(0, 0, GroundScene::kDefaultMaxDropM + 0.5).has_value());
  EXPECT_NEAR(*s.WithMaxDrop(10).GroundHeightBelow({0, 0, 7}), 0.0, 1e-9);
  EXPECT_FALSE(s.GroundHeightBelow({NAN, 0, 1}).has_value());
  // Far outside the octree's range (+-1638.4 m at 5 cm): no ground, and no out-of-range
  // double-to-int conversion inside octomap (UBSan caught one; filters/octree_key.h).
  EXPECT_FALSE(h(1e9, 0, 1.0).has_value());
  EXPECT_FALSE(h(0, -1e12, 1.0).has_value());
  EXPECT_FALSE(h(0, 0, 1e10).has_value());
  EXPECT_FALSE(h(1700, 0, 1.0).has_value());
  EXPECT_THROW(GroundScene::FromBoxes({Box(1e9, 0, 0, 1e9 + 1, 1, 1)}, kRes), Error);
  // Shifted: the whole scene moves up.
  const GroundScene up = s.Shifted(0.25);
  EXPECT_NEAR(*up.GroundHeightBelow({1.0, 0, 1.0}), 0.55, 1e-9);
  EXPECT_NEAR(*up.GroundHeightBelow({0, 0, 0.1}), 0.25, 1e-9);  // 15 cm inside the floor
  EXPECT_THAT(up.Describe(), HasSubstr("shifted +0.250 m"));
}

TEST(GroundScene, FacesOffTheGridAreQuantisedToVoxels) {
  // A voxel is solid when its centre is inside the box: a top at 0.37 m keeps the voxel
  // [0.30, 0.35) (centre 0.325) and not [0.35, 0.40) (centre 0.375), so the surface is 0.35.
  const GroundScene s = GroundScene::FromBoxes({Box(-1, -1, -0.1, 1, 1, 0.37)}, kRes);
  EXPECT_NEAR(*s.GroundHeightBelow({0, 0, 1}), 0.35, 1e-9);
}

TEST(GroundScene, FlatFloorIsExact) {
  const GroundScene f = GroundScene::FlatFloor(0.123);
  EXPECT_TRUE(f.is_flat_floor());
  EXPECT_DOUBLE_EQ(*f.GroundHeightBelow({100, -40, 1.0}), 0.123);
  EXPECT_DOUBLE_EQ(*f.GroundHeightBelow({0, 0, -0.5}), 0.123);  // below: buried 0.623 m
  EXPECT_FALSE(f.GroundHeightBelow({0, 0, 0.123 + GroundScene::kDefaultMaxDropM + 0.1}));
  EXPECT_DOUBLE_EQ(*f.Shifted(-0.023).GroundHeightBelow({0, 0, 1}), 0.1);
  EXPECT_EQ(f.occupied_leaves(), 0u);
  EXPECT_THROW(f.Save(fs::temp_directory_path() / "never.bt"), Error);
}

// The definition of GroundHeightBelow, walked over the boxes directly: voxel columns of the
// grid, a voxel solid when its centre is in a box.
std::optional<double> BruteForceHeight(const std::vector<Eigen::AlignedBox3d>& boxes,
                                       const Eigen::Vector3d& p, double max_drop) {
  auto centre = [](double c) { return (std::floor(c / kRes) + 0.5) * kRes; };
  const double cx = centre(p.x()), cy = centre(p.y());
  auto solid = [&](long k) {
    const Eigen::Vector3d c(cx, cy, (k + 0.5) * kRes);
    for (const auto& b : boxes) {
      if (b.contains(c)) return true;
    }
    return false;
  };
  const long k0 = static_cast<long>(std::floor(p.z() / kRes));
  const long steps = static_cast<long>(std::ceil(max_drop / kRes - 1e-9));
  if (solid(k0)) {
    long k = k0;
    while (solid(k) && k - k0 < steps) ++k;
    return (solid(k) ? k + 1 : k) * kRes;
  }
  for (long k = k0 - 1; k0 - k <= steps; --k) {
    if (solid(k)) return (k + 1) * kRes;
  }
  return std::nullopt;
}

TEST(GroundScene, RandomPointsMatchABruteForceColumnWalk) {
  // Steps and overlapping boxes; points on and off the grid, in air and inside solids.
  const std::vector<Eigen::AlignedBox3d> boxes = {
      Box(-1.5, -1.5, -0.2, 1.5, 1.5, 0), Box(0.2, -1.0, 0, 1.2, 0.0, 0.15),
      Box(0.2, -1.0, 0, 0.7, 0.0, 0.45), Box(-1.0, 0.3, 0.6, 0.2, 1.0, 0.8)};  // a table top
  const GroundScene s = GroundScene::FromBoxes(boxes, kRes).WithMaxDrop(1.0);
  std::mt19937_64 rng(20240501);
  std::uniform_real_distribution<double> xy(-1.8, 1.8), z(-0.4, 1.4);
  int hits = 0, buried = 0;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3d p(xy(rng), xy(rng), z(rng));
    if (i % 3 == 0) p = (p / kRes).array().round().matrix() * kRes;  // exactly on voxel faces
    // Skip points within a hair of a voxel face on x/y (float rounding in octomap's keys).
    const Eigen::Vector3d f = (p / kRes).array() - (p / kRes).array().floor();
    if (i % 3 != 0 && (f.head<2>().array().min(1.0 - f.head<2>().array()) < 1e-6).any()) continue;
    const auto want = BruteForceHeight(boxes, p, 1.0);
    const auto got = s.GroundHeightBelow(p);
    ASSERT_EQ(got.has_value(), want.has_value()) << p.transpose();
    if (want) {
      EXPECT_NEAR(*got, *want, 1e-9) << p.transpose();
      ++hits;
      if (*want > p.z()) ++buried;
    }
  }
  EXPECT_GT(hits, 1200);  // of ~3000 points, about half over a solid
  EXPECT_GT(buried, 100);
}

TEST(GroundScene, BtRoundTripKeepsEveryHeight) {
  testing::ScratchDir dir("ground_scene_bt");
  const GroundScene s = GroundScene::FromBoxes(FloorAndPlatform(), kRes);
  const fs::path file = dir / "stage.bt";
  s.Save(file);
  // octomap itself reads the file: same resolution and leaves.
  octomap::OcTree direct(0.1);
  ASSERT_TRUE(direct.readBinary(file.string()));
  EXPECT_DOUBLE_EQ(direct.getResolution(), kRes);
  EXPECT_EQ(direct.getNumLeafNodes(), s.tree()->getNumLeafNodes());

  const GroundScene back = GroundScene::Load(file);
  EXPECT_EQ(back.occupied_leaves(), s.occupied_leaves());
  EXPECT_GT(back.occupied_leaves(), 0u);
  EXPECT_THAT(back.Describe(), HasSubstr(file.string()));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-2.2, 2.2), z(-0.3, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(xy(rng), xy(rng), z(rng));
    const auto a = s.GroundHeightBelow(p), b = back.GroundHeightBelow(p);
    ASSERT_EQ(a.has_value(), b.has_value()) << p.transpose();
    if (a) {
      EXPECT_DOUBLE_EQ(*a, *b);
    }
  }
}

TEST(GroundScene, BrokenFilesAreErrorsNamingTheFile) {
  testing::ScratchDir dir("ground_scene_bad");
  auto load_error = [](const fs::path& p) -> std::string {
    try {
      GroundScene::Load(p);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_THAT(load_error(dir / "missing.bt"), HasSubstr((dir / "missing.bt").string()));
  EXPECT_THAT(load_error(dir / "missing.bt"), HasSubstr("not found"));

  const fs::path good = dir / "good.bt";
  GroundScene::FromBoxes(FloorAndPlatform(), kRes).Save(good);
  const std::string bytes = ReadBytes(good);
  const size_t data = bytes.find("\ndata\n");
  ASSERT_NE(data, std::string::npos);

  // Truncated anywhere (inside the header, or inside the node data): an Error, never a crash
  // or a half tree.
  for (size_t keep :
       {size_t{5}, data, data + 7, data + 8, (data + bytes.size()) / 2, bytes.size() - 1}) {
    const fs::path cut = dir / ("cut" + std::to_string(keep) + ".bt");
    WriteBytes(cut, bytes.substr(0, keep));
    const std::string e = load_error(cut);
    EXPECT_THAT(e, HasSubstr(cut.string())) << "kept " << keep << " of " << bytes.size();
  }
  // A header that promises another node count.
  {
    std::string wrong = bytes;
    const size_t at = wrong.find("size ");
    ASSERT_NE(at, std::string::npos);
    wrong.replace(at, wrong.find('\n', at) - at, "size 3");
    WriteBytes(dir / "count.bt", wrong);
    EXPECT_THAT(load_error(dir / "count.bt"), HasSubstr("header says 3"));
  }
  // Not a tree at all.
  WriteBytes(dir / "text.bt", "solid ground\n");
  EXPECT_THAT(load_error(dir / "text.bt"), HasSubstr("not an OctoMap binary tree"));
  // Random bytes after a valid header: rejected by the structure check, not parsed blindly.
  {
    std::mt19937_64 rng(3);
    std::string noise = bytes.substr(0, data + 6);
    for (int i = 0; i < 4000; ++i) noise.push_back(static_cast<char>(rng() & 0xff));
    WriteBytes(dir / "noise.bt", noise);
    EXPECT_THAT(load_error(dir / "noise.bt"), HasSubstr((dir / "noise.bt").string()));
  }
}

// ---- the human_plausibility stage against a scene --------------------------------------------

// The first clean sequence of a small demo corpus after `load`, and where its feet are.
class PlatformTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path corpus = testing::DemoCorpus(4, 6, 31);
    harness_ = new testing::StageHarness;
    clean_ = new curation::Sequence(harness_->CleanSequence(corpus, {"load"}));
    const io::SmplxMotion& m = *clean_->motion;
    const auto kp = retarget::ComputeHumanKeypoints(m, retarget::SkeletonForMotion(m, nullptr),
                                                    retarget::HumanFkOptions::BodyOnly());
    namespace sj = retarget::smplx_joint;
    feet_min_ = Eigen::Vector2d::Constant(1e9);
    feet_max_ = -feet_min_;
    for (int t = 0; t < m.frames(); ++t) {
      for (int j : {sj::kLeftAnkle, sj::kRightAnkle, sj::kLeftFoot, sj::kRightFoot}) {
        feet_min_ = feet_min_.cwiseMin(kp.position(t, j).head<2>());
        feet_max_ = feet_max_.cwiseMax(kp.position(t, j).head<2>());
      }
    }
    scratch_ = new testing::ScratchDir("ground_scene_platform");
  }
  static void TearDownTestSuite() {
    delete scratch_;
    delete clean_;
    delete harness_;
  }

  // The clean sequence moved by (dx, dy, dz) in the robot frame W (x_W = z_S, y_W = x_S,
  // z_W = y_S: retarget/frame_conversion.h).
  static curation::Sequence Moved(double dx, double dy, double dz) {
    curation::Sequence s = *clean_;
    s.motion->trans.col(2).array() += dx;
    s.motion->trans.col(0).array() += dy;
    s.motion->trans.col(1).array() += dz;
    return s;
  }

  StageResult Run(const curation::Sequence& seq, const fs::path& scene) const {
    curation::Sequence s = seq;
    return harness_->Make("human_plausibility", {"scene=" + scene.string()})->Process(s);
  }

  static testing::StageHarness* harness_;
  static curation::Sequence* clean_;
  static Eigen::Vector2d feet_min_, feet_max_;  // the feet's footprint (x, y in W) over frames
  static testing::ScratchDir* scratch_;
};
testing::StageHarness* PlatformTest::harness_ = nullptr;
curation::Sequence* PlatformTest::clean_ = nullptr;
Eigen::Vector2d PlatformTest::feet_min_, PlatformTest::feet_max_;
testing::ScratchDir* PlatformTest::scratch_ = nullptr;

TEST_F(PlatformTest, StandingOnARaisedPlatformIsKeptBesideItIsFloating) {
  // A 0.4 m platform, 1.6 m square, centred 3 m ahead of the speaker, on a 10 m floor (top 0).
  const double h = 0.4;
  const Eigen::Vector2d centre(3.0, 0.0);
  ASSERT_LT((feet_max_ - feet_min_).maxCoeff(), 1.0) << "the speaker does not stand still";
  const fs::path bt = *scratch_ / "platform.bt";
  GroundScene::FromBoxes({Box(-5, -5, -0.2, 5, 5, 0), Box(centre.x() - 0.8, centre.y() - 0.8, 0,
                                                          centre.x() + 0.8, centre.y() + 0.8, h)},
                         kRes)
      .Save(bt);
  const Eigen::Vector2d on = centre - 0.5 * (feet_min_ + feet_max_);
  const Eigen::Vector2d beside = on + Eigen::Vector2d(0.0, 3.0);  // 3 m to the left: the floor

  // On the platform, raised by its height: the feet are on its top face.
  const StageResult kept = Run(Moved(on.x(), on.y(), h), bt);
  ASSERT_EQ(kept.decision, Decision::kKeep) << kept.reason << ": " << kept.details;
  EXPECT_NEAR(kept.metrics.at("ground_z_m"), h, 1e-6);
  EXPECT_NEAR(kept.metrics.at("float_height_max_m"), 0.0, 1e-6);
  EXPECT_EQ(kept.metrics.at("scene_flat_floor"), 0.0);

  // Beside it, still raised by h: h above the floor on every frame, so the whole take floats.
  const curation::Sequence raised = Moved(beside.x(), beside.y(), h);
  const StageResult floating = Run(raised, bt);
  EXPECT_EQ(floating.decision, Decision::kDrop);
  EXPECT_EQ(floating.reason, "floating") << floating.details;
  EXPECT_NEAR(floating.metrics.at("float_height_max_m"), h, 1e-6);
  EXPECT_NEAR(floating.metrics.at("float_max_s"), raised.frames() / raised.fps(), 1e-9);
  ASSERT_EQ(floating.bad_frames.size(), 1u);
  EXPECT_EQ(floating.bad_frames[0].begin, 0);
  EXPECT_EQ(floating.bad_frames[0].end, raised.frames());
  EXPECT_THAT(floating.details, HasSubstr(bt.string()));

  // The default scene (a flat floor at the take's own median foot height) cannot tell: kept.
  curation::Sequence s = raised;
  EXPECT_EQ(harness_->Make("human_plausibility")->Process(s).decision, Decision::kKeep);

  // On the platform's spot but not raised: the feet are inside it, h deep.
  const StageResult sunk = Run(Moved(on.x(), on.y(), 0.0), bt);
  EXPECT_EQ(sunk.reason, "ground_penetration") << sunk.details;
  EXPECT_NEAR(sunk.metrics.at("penetration_max_m"), h, 1e-6);

  // scene_offset_z_m moves the scene: with the platform lowered by h the raised take sinks...
  curation::Sequence on_top = Moved(on.x(), on.y(), h);
  EXPECT_EQ(harness_
                ->Make("human_plausibility",
                       {"scene=" + bt.string(), "scene_offset_z_m=" + std::to_string(-h)})
                ->Process(on_top)
                .reason,
            "floating");
  // ...and the take moved beside the platform but not raised stands on the floor.
  EXPECT_EQ(Run(Moved(beside.x(), beside.y(), 0.0), bt).decision, Decision::kKeep);
}

TEST_F(PlatformTest, AnUnloadableSceneIsAConfigErrorOrAFailNamingTheFile) {
  const curation::StageInfo* info = harness_->registry().Find("human_plausibility");
  ASSERT_NE(info, nullptr);
  ASSERT_TRUE(info->validate);
  const fs::path job_dir = *scratch_ / "job";
  fs::create_directories(job_dir);
  GroundScene::FromBoxes({Box(-1, -1, -0.1, 1, 1, 0)}, kRes).Save(job_dir / "room.bt");
  auto problems = [&](const std::string& scene) {
    curation::Params p = curation::DefaultParams(info->params);
    p.Set("scene", scene, true);
    curation::Diagnostics d((job_dir / "job.yaml").string());
    info->validate(p, "stages[1] (human_plausibility).params", nullptr, &d);
    std::string all;
    for (const auto& item : d.items()) all += item.key + ": " + item.message + "\n";
    return all;
  };
  EXPECT_EQ(problems(""), "");
  EXPECT_EQ(problems("room.bt"), "");  // relative to the job file's folder
  EXPECT_EQ(problems((job_dir / "room.bt").string()), "");
  EXPECT_THAT(problems("nowhere.bt"), HasSubstr("params.scene: scene "));
  EXPECT_THAT(problems("nowhere.bt"), HasSubstr((job_dir / "nowhere.bt").string()));
  EXPECT_THAT(problems("room.obj"), HasSubstr(".bt"));

  // A stage made without validation fails each sequence, naming the file.
  curation::Sequence s = *clean_;
  const StageResult r = Run(s, *scratch_ / "nowhere.bt");
  EXPECT_EQ(r.decision, Decision::kFail);
  EXPECT_EQ(r.reason, "scene_unreadable");
  EXPECT_THAT(r.details, HasSubstr((*scratch_ / "nowhere.bt").string()));
}

TEST_F(PlatformTest, AJobResolvesTheSceneAgainstItsFolder) {
  // End to end: `scene: room.bt` next to the job file works; a missing one stops the job before
  // any sequence is processed, naming the key and the file.
  const fs::path dir = *scratch_ / "e2e";
  fs::create_directories(dir);
  GroundScene::FromBoxes({Box(-5, -5, -0.2, 5, 5, 0)}, kRes).Save(dir / "room.bt");
  auto job = [&](const std::string& scene) {
    testing::WriteTextFile(
        dir / "job.yaml",
        "name: scene\ncorpus:\n  path: " + testing::DemoCorpus(4, 6, 31).string() +
            "\nstages:\n  - stage: load\n  - stage: human_plausibility\n"
            "    params: {scene: " +
            scene + "}\nrun:\n  progress: none\n");
    return dir / "job.yaml";
  };
  const testing::CommandResult ok =
      testing::RunIkeer("run " + job("room.bt").string() + " --out " + (dir / "out").string());
  EXPECT_TRUE(ok.exit_code == 0 || ok.exit_code == 3) << ok.output;  // 3: truncated_npz fails
  EXPECT_FALSE(testing::ReadLines(dir / "out" / "manifest.jsonl").empty()) << ok.output;

  const testing::CommandResult bad =
      testing::RunIkeer("run " + job("gone.bt").string() + " --out " + (dir / "out2").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;  // cli::kExitConfigError
  EXPECT_THAT(bad.output, HasSubstr("params.scene"));
  EXPECT_THAT(bad.output, HasSubstr((dir / "gone.bt").string()));
  EXPECT_FALSE(fs::exists(dir / "out2" / "manifest.jsonl"));
}

}  // namespace
}  // namespace ikeer::filters
