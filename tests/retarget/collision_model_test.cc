// The self-collision capsules (retarget/collision_model.h) and the G1's collision.yaml.
// Oracles: a brute-force sampled segment distance, hand-derived sphere distances, the G1's own
// FK in the zero pose (collision-free) and in a pose that swings the left forearm through the
// chest, and the loader's errors for broken files.
#include "retarget/collision_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/g1_fixture.h"
#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::G1;

using ikeer::testing::ScratchDir;
using ikeer::testing::SourceDir;
using ikeer::testing::WriteTextFile;

const CollisionModel& G1Collision() {
  static const CollisionModel m = CollisionModel::Load(G1().collision_path, G1().model);
  return m;
}

// min over an n x n grid of (s, t) of ‖p(s) − q(t)‖.
double BruteForceDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, int n) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector3d p = p0 + (p1 - p0) * (static_cast<double>(i) / n);
    for (int j = 0; j <= n; ++j) {
      const Eigen::Vector3d q = q0 + (q1 - q0) * (static_cast<double>(j) / n);
      best = std::min(best, (p - q).norm());
    }
  }
  return best;
}

TEST(SegmentDistanceTest, MatchesBruteForceSampling) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_point = [&] { return Eigen::Vector3d(u(rng), u(rng), u(rng)); };
  constexpr int kGrid = 300;
  int cases = 0;
  for (int c = 0; c < 150; ++c) {
    Eigen::Vector3d p0 = random_point(), p1 = random_point();
    Eigen::Vector3d q0 = random_point(), q1 = random_point();
    // Special shapes along the way: points, parallel and collinear segments, crossing lines.
    switch (c % 6) {
      case 1:
        p1 = p0;
        break;  // a point
      case 2:
        p1 = p0, q1 = q0;
        break;  // two points
      case 3:
        q1 = q0 + 0.7 * (p1 - p0);
        break;  // parallel
      case 4:
        q0 = p0 + 0.3 * (p1 - p0), q1 = p0 + 1.6 * (p1 - p0);
        break;   // collinear
      case 5: {  // crossing: both midpoints at one place
        const Eigen::Vector3d d = q1 - q0;
        q0 = 0.5 * (p0 + p1) - 0.5 * d;
        q1 = q0 + d;
        break;
      }
      default:
        break;
    }
    const SegmentClosestPoints r = ClosestPointsOnSegments(p0, p1, q0, q1);
    const double brute = BruteForceDistance(p0, p1, q0, q1, kGrid);
    // The closest points lie on the segments and are as far apart as reported.
    EXPECT_GE(r.s, 0.0);
    EXPECT_LE(r.s, 1.0);
    EXPECT_GE(r.t, 0.0);
    EXPECT_LE(r.t, 1.0);
    EXPECT_NEAR((r.c_p - (p0 + r.s * (p1 - p0))).norm(), 0.0, 1e-12);
    EXPECT_NEAR((r.c_q - (q0 + r.t * (q1 - q0))).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.distance, (r.c_p - r.c_q).norm(), 1e-12);
    // A true minimum is never above a sample; the grid is within half a step of it.
    const double step = 0.5 / kGrid * ((p1 - p0).norm() + (q1 - q0).norm());
    EXPECT_LE(r.distance, brute + 1e-12) << "case " << c;
    EXPECT_GE(r.distance, brute - step - 1e-12) << "case " << c;
    ++cases;
  }
  EXPECT_EQ(cases, 150);
}

TEST(SegmentDistanceTest, HandDerivedCases) {
  // Crossing at right angles, 0.5 apart in z: the closest points are the crossing points.
  const SegmentClosestPoints r =
      ClosestPointsOnSegments({-1, 0, 0}, {1, 0, 0}, {0, -1, 0.5}, {0, 1, 0.5});
  EXPECT_NEAR(r.distance, 0.5, 1e-15);
  EXPECT_NEAR(r.s, 0.5, 1e-15);
  EXPECT_NEAR(r.t, 0.5, 1e-15);
  // Endpoint to endpoint: [0,1] and [2,3] on one line are 1 apart.
  EXPECT_NEAR(ClosestPointsOnSegments({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}).distance, 1.0,
              1e-15);
  // Spheres (zero-length capsules): |c1 − c2| − r1 − r2, with sign.
  EXPECT_NEAR(CapsuleSignedDistance({0, 0, 0}, {0, 0, 0}, 0.1, {0.3, 0.4, 0}, {0.3, 0.4, 0}, 0.2),
              0.5 - 0.3, 1e-15);
  EXPECT_NEAR(CapsuleSignedDistance({0, 0, 0}, {0, 0, 0}, 0.3, {0.3, 0.4, 0}, {0.3, 0.4, 0}, 0.4),
              -0.2, 1e-15);
  // Two parallel capsules 0.1 apart with radii 0.03 + 0.04: gap 0.03.
  EXPECT_NEAR(CapsuleSignedDistance({0, 0, 0}, {0, 0, 1}, 0.03, {0.1, 0, 0.2}, {0.1, 0, 0.8}, 0.04),
              0.03, 1e-15);
}

TEST(CollisionModelTest, G1FileLoadsEveryLinkItNames) {
  const CollisionModel& m = G1Collision();
  EXPECT_EQ(G1().collision_path, SourceDir() / "configs/robots/unitree_g1_29dof/collision.yaml");
  ASSERT_GT(m.num_capsules(), 20);
  std::set<std::string> links;
  for (const CollisionCapsule& c : m.capsules()) {
    links.insert(c.link);
    EXPECT_GT(c.radius, 0.0);
    EXPECT_EQ(G1().model.frame(c.frame).name, c.link);
    EXPECT_EQ(G1().model.frame(c.frame).body, c.body);
  }
  for (const char* link : {"pelvis", "torso_link", "head_link", "left_rubber_hand",
                           "right_knee_link", "left_ankle_roll_link"}) {
    EXPECT_EQ(links.count(link), 1u) << link;
  }
  // Pairs: different bodies only (torso and head share one), none of the ignored ones.
  std::set<std::pair<std::string, std::string>> ignored(m.ignored_links().begin(),
                                                        m.ignored_links().end());
  EXPECT_GT(ignored.size(), 10u);
  for (const auto& [a, b] : m.pairs()) {
    ASSERT_LT(a, b);
    const CollisionCapsule& ca = m.capsule(a);
    const CollisionCapsule& cb = m.capsule(b);
    EXPECT_NE(ca.body, cb.body) << ca.link << " " << cb.link;
    EXPECT_EQ(ignored.count(std::minmax(ca.link, cb.link)), 0u) << ca.link << " " << cb.link;
    EXPECT_FALSE((ca.link == "torso_link" && cb.link == "head_link") ||
                 (ca.link == "head_link" && cb.link == "torso_link"));
  }
  // Every pair that is neither same-body nor ignored is checked: count them independently.
  int expected = 0;
  for (int a = 0; a < m.num_capsules(); ++a) {
    for (int b = a + 1; b < m.num_capsules(); ++b) {
      if (m.capsule(a).body == m.capsule(b).body) continue;
      if (ignored.count(std::minmax(m.capsule(a).link, m.capsule(b).link)) > 0) continue;
      ++expected;
    }
  }
  EXPECT_EQ(static_cast<int>(m.pairs().size()), expected);
}

// FK of the G1 at `q` (root at the origin, upright).
RobotData<double> Fk(const Eigen::VectorXd& q) {
  RobotData<double> data(G1().model);
  ForwardKinematics(G1().model, Eigen::Vector3d(0, 0, 0.79), Eigen::Matrix3d::Identity(), q, &data);
  return data;
}

TEST(CollisionModelTest, G1ZeroPoseIsCollisionFree) {
  const CollisionModel& m = G1Collision();
  const RobotData<double> data = Fk(Eigen::VectorXd::Zero(G1().model.num_q()));
  const std::vector<double> d = m.PairDistances(data);
  ASSERT_EQ(d.size(), m.pairs().size());
  double closest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < d.size(); ++i) {
    const CollisionCapsule& a = m.capsule(m.pairs()[i].first);
    const CollisionCapsule& b = m.capsule(m.pairs()[i].second);
    EXPECT_GT(d[i], 0.0) << a.link << " vs " << b.link;
    closest = std::min(closest, d[i]);
  }
  const SelfContact c = m.Deepest(data);
  EXPECT_NEAR(c.depth_m, -closest, 1e-15);
  std::printf("G1 zero pose: %zu pairs, closest gap %.4f m (%s vs %s)\n", d.size(), closest,
              m.capsule(c.capsule_a).link.c_str(), m.capsule(c.capsule_b).link.c_str());
  // Independent check of one pair in world coordinates: the two knees' capsules, recomputed
  // from the link frames by FK and the file's figures (segment (0,0,0)-(0,0,-0.3), r 0.039).
  const RobotModel& model = G1().model;
  const auto knee = [&](const char* link) {
    const Pose<double> X = retarget::FramePose(model, data, model.FrameIndex(link));
    return std::make_pair(X.p, X * Eigen::Vector3d(0, 0, -0.3));
  };
  const auto [l0, l1] = knee("left_knee_link");
  const auto [r0, r1] = knee("right_knee_link");
  const double knees = BruteForceDistance(l0, l1, r0, r1, 400) - 2 * 0.039;
  for (size_t i = 0; i < d.size(); ++i) {
    if (m.capsule(m.pairs()[i].first).link == "left_knee_link" &&
        m.capsule(m.pairs()[i].second).link == "right_knee_link") {
      EXPECT_NEAR(d[i], knees, 1e-3);
    }
  }
}

TEST(CollisionModelTest, LeftHandDrivenIntoTheChestCollides) {
  // The left upper arm out sideways and back (roll 0.8, pitch 0.3), turned inwards about itself
  // (yaw −1.5) and the elbow flexed to 150 deg (−1.0): the forearm points at the sternum and
  // the hand ends inside the chest (found by a grid search for the hand centre nearest the
  // torso's axis; every angle is within the URDF limits).
  const RobotModel& model = G1().model;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
  q(model.JointIndex("left_shoulder_pitch_joint")) = 0.3;
  q(model.JointIndex("left_shoulder_roll_joint")) = 0.8;
  q(model.JointIndex("left_shoulder_yaw_joint")) = -1.5;
  q(model.JointIndex("left_elbow_joint")) = -1.0;
  for (int j = 0; j < model.num_q(); ++j) {
    ASSERT_GE(q(j), model.joint(j).lower);
    ASSERT_LE(q(j), model.joint(j).upper);
  }
  const RobotData<double> data = Fk(q);
  const CollisionModel& m = G1Collision();
  const SelfContact c = m.Deepest(data);
  ASSERT_GE(c.capsule_a, 0);
  const std::string a = m.capsule(c.capsule_a).link, b = m.capsule(c.capsule_b).link;
  std::printf("left hand in the chest: depth %.4f m (%s vs %s)\n", c.depth_m, a.c_str(), b.c_str());
  EXPECT_GT(c.depth_m, 0.05);
  const std::set<std::string> arm = {"left_elbow_link", "left_wrist_pitch_link",
                                     "left_wrist_yaw_link", "left_rubber_hand"};
  EXPECT_TRUE((a == "torso_link" && arm.count(b)) || (b == "torso_link" && arm.count(a)))
      << a << " vs " << b;
  // Only the left arm meets the torso: every overlapping pair is (torso, left arm link).
  const std::vector<double> d = m.PairDistances(data);
  for (size_t i = 0; i < d.size(); ++i) {
    if (d[i] >= 0) continue;
    const std::string la = m.capsule(m.pairs()[i].first).link;
    const std::string lb = m.capsule(m.pairs()[i].second).link;
    EXPECT_TRUE((la == "torso_link" && arm.count(lb)) || (lb == "torso_link" && arm.count(la)))
        << la << " vs " << lb;
  }
  // Oracle without the capsules' pairing code: the hand centre point (robot.yaml) lies inside
  // the torso capsule, by a point-to-segment distance computed here.
  const Eigen::Vector3d hand = data.p_WP[model.PointIndex("left_hand_center")];
  const Pose<double> X_WT = retarget::FramePose(model, data, model.FrameIndex("torso_link"));
  const Eigen::Vector3d t0 = X_WT * Eigen::Vector3d(0.001, 0, 0.115);
  const Eigen::Vector3d t1 = X_WT * Eigen::Vector3d(0.001, 0, 0.187);
  const double along = std::clamp((hand - t0).dot(t1 - t0) / (t1 - t0).squaredNorm(), 0.0, 1.0);
  EXPECT_LT((t0 + along * (t1 - t0) - hand).norm(), 0.087);
  // The same arm turned outwards instead (yaw +1.5) is clear of everything.
  q(model.JointIndex("left_shoulder_yaw_joint")) = 1.5;
  EXPECT_LT(m.Deepest(Fk(q)).depth_m, 0.0);
}

// Loads `text` as a collision file and expects an Error naming the file and each of `parts`.
void ExpectLoadError(const std::string& text, const std::vector<std::string>& parts) {
  const ScratchDir dir("collision_model");
  const std::filesystem::path path = dir / "collision.yaml";
  WriteTextFile(path, text);
  try {
    CollisionModel::Load(path, G1().model);
    ADD_FAILURE() << "no Error for:\n" << text;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    for (const std::string& part : parts) {
      EXPECT_NE(what.find(part), std::string::npos) << "lacks '" << part << "': " << what;
    }
  }
}

TEST(CollisionModelTest, BrokenFilesNameFileAndKey) {
  const std::string ok_capsule = "{a: [0, 0, 0], b: [0, 0, -0.3], radius: 0.04}";
  // The fixture mechanism works.
  {
    const ScratchDir dir("collision_model");
    WriteTextFile(dir / "c.yaml", "capsules:\n  left_knee_link:\n    - " + ok_capsule +
                                      "\n  right_knee_link:\n    - " + ok_capsule + "\n");
    const CollisionModel m = CollisionModel::Load(dir / "c.yaml", G1().model);
    EXPECT_EQ(m.num_capsules(), 2);
    EXPECT_EQ(m.pairs().size(), 1u);
  }
  ExpectLoadError("capsules:\n  left_knee_lnk:\n    - " + ok_capsule + "\n",
                  {"capsules.left_knee_lnk", "'left_knee_lnk'", "not in URDF"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - {a: [0, 0, 0], b: [0, 0, 1], radius: 0}\n",
                  {"capsules.left_knee_link[0].radius", "> 0"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - {a: [0, 0], b: [0, 0, 1], radius: 0.1}\n",
                  {"capsules.left_knee_link[0].a"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - {a: [0, 0, 0], b: [0, 0, 1], r: 0.1}\n",
                  {"capsules.left_knee_link[0].r", "unknown key"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - {a: [0, 0, 0], radius: 0.1}\n",
                  {"capsules.left_knee_link[0]", "b"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - " + ok_capsule + "\nignore:\n  - []\n",
                  {"ignore", "unknown key"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - " + ok_capsule +
                      "\nignore_pairs:\n  - [left_knee_link, right_knee_link]\n",
                  {"ignore_pairs[0]", "'right_knee_link'", "no capsules"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - " + ok_capsule +
                      "\nignore_pairs:\n  - [left_knee_link, right_kne_link]\n",
                  {"ignore_pairs[0]", "'right_kne_link'", "not in URDF"});
  ExpectLoadError("capsules:\n  left_knee_link:\n    - " + ok_capsule +
                      "\nignore_pairs:\n  - [left_knee_link]\n",
                  {"ignore_pairs[0]", "two links"});
  ExpectLoadError("ignore_pairs: []\n", {"capsules"});
}

TEST(CollisionModelTest, MissingFileIsAnErrorNamingIt) {
  const ScratchDir dir("collision_model");
  try {
    CollisionModel::Load(dir / "absent.yaml", G1().model);
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.yaml"), std::string::npos) << e.what();
  }
}

// robot.yaml's optional `collision` key: resolved against robot.yaml's folder, absent = empty.
TEST(CollisionModelTest, RobotYamlCollisionKey) {
  const ScratchDir dir("collision_model");
  const std::filesystem::path g1 = SourceDir() / "configs/robots/unitree_g1_29dof";
  std::string yaml = testing::ReadTextFile(g1 / "robot.yaml");
  const std::string urdf = "urdf: g1_29dof.urdf";
  yaml.replace(yaml.find(urdf), urdf.size(), "urdf: " + (g1 / "g1_29dof.urdf").string());
  const std::string key = "collision: collision.yaml";
  ASSERT_NE(yaml.find(key), std::string::npos);
  // Relative: beside the robot.yaml that names it (a missing file is the filter's to report).
  WriteTextFile(dir / "robot.yaml", yaml);
  EXPECT_EQ(LoadRobotDescription(dir / "robot.yaml").collision_path, dir / "collision.yaml");
  // Absent.
  std::string without = yaml;
  without.replace(without.find(key), key.size(), "");
  WriteTextFile(dir / "robot.yaml", without);
  EXPECT_TRUE(LoadRobotDescription(dir / "robot.yaml").collision_path.empty());
  // Not a file name.
  std::string bad = yaml;
  bad.replace(bad.find(key), key.size(), "collision: [a, b]");
  WriteTextFile(dir / "robot.yaml", bad);
  try {
    LoadRobotDescription(dir / "robot.yaml");
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("collision"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find((dir / "robot.yaml").string()), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ikeer::retarget
