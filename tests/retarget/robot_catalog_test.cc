// The project's robot descriptions (configs/robots/<robot>/) against their makers' published
// files in ../shared/robots: the same links and joints with the same origins, axes, limits and
// inertials (both read through urdfdom), the same FK of every link and the same CoM on random
// configurations; each URDF mesh-free with a NOTICE crediting the maker; and each robot.yaml +
// keypoint map loading with the joint count the maker publishes, level soles and sane scales.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::SharedDir;
using ikeer::testing::SourceDir;

struct RobotCase {
  const char* folder;               // configs/robots/<folder>
  const char* urdf;                 // the project's URDF in that folder
  const char* reference;            // the maker's URDF under ../shared/robots
  const char* map;                  // configs/keypoint_maps/<map>
  int dof;                          // as the maker publishes it
  std::vector<std::string> notice;  // what NOTICE must carry
};

std::ostream& operator<<(std::ostream& os, const RobotCase& c) { return os << c.folder; }

const std::vector<std::string> kBsd3 = {
    "BSD 3-Clause",
    "LICENSE-NOTE.md",
    "Redistributions of source code must retain the above copyright notice",
    "Redistributions in binary form must reproduce the above copyright notice",
    "Neither the name of the copyright holder",
    "THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS \"AS IS\""};

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class RobotCatalogTest : public ::testing::TestWithParam<RobotCase> {
 protected:
  std::filesystem::path Dir() const { return SourceDir() / "configs/robots" / GetParam().folder; }
};

Eigen::Quaterniond Quat(const urdf::Rotation& r) { return Eigen::Quaterniond(r.w, r.x, r.y, r.z); }
Eigen::Vector3d Vec(const urdf::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

TEST_P(RobotCatalogTest, UrdfIsMeshFreeAndNoticeIsComplete) {
  const std::string urdf = ReadTextFile(Dir() / GetParam().urdf);
  for (const char* tag : {"<mesh", "<visual", "<material", "STL", "<mujoco"}) {
    EXPECT_EQ(urdf.find(tag), std::string::npos) << tag;
  }
  const std::string notice = ReadTextFile(Dir() / "NOTICE");
  for (const std::string& part : GetParam().notice) {
    EXPECT_NE(notice.find(part), std::string::npos) << part;
  }
}

TEST_P(RobotCatalogTest, MatchesTheMakersUrdf) {
  if (SharedDir().empty()) GTEST_SKIP() << "shared reference data not present";
  const std::filesystem::path ref_path = SharedDir() / "robots" / GetParam().reference;
  if (!std::filesystem::exists(ref_path)) GTEST_SKIP() << ref_path << " not present";
  const std::filesystem::path own_path = Dir() / GetParam().urdf;
  const urdf::ModelInterfaceSharedPtr ref = urdf::parseURDF(ReadTextFile(ref_path));
  const urdf::ModelInterfaceSharedPtr own = urdf::parseURDF(ReadTextFile(own_path));
  ASSERT_NE(ref, nullptr);
  ASSERT_NE(own, nullptr);

  std::set<std::string> ref_links, own_links;
  for (const auto& [name, link] : ref->links_) ref_links.insert(name);
  for (const auto& [name, link] : own->links_) own_links.insert(name);
  EXPECT_EQ(own_links, ref_links);
  ASSERT_EQ(own->joints_.size(), ref->joints_.size());
  int movable = 0;
  for (const auto& [name, rj] : ref->joints_) {
    const urdf::JointConstSharedPtr oj = own->getJoint(name);
    ASSERT_NE(oj, nullptr) << name;
    EXPECT_EQ(oj->type, rj->type) << name;
    EXPECT_EQ(oj->parent_link_name, rj->parent_link_name) << name;
    EXPECT_EQ(oj->child_link_name, rj->child_link_name) << name;
    const urdf::Pose& ro = rj->parent_to_joint_origin_transform;
    const urdf::Pose& oo = oj->parent_to_joint_origin_transform;
    EXPECT_LT((Vec(oo.position) - Vec(ro.position)).norm(), 1e-12) << name;
    EXPECT_LT(Quat(oo.rotation).angularDistance(Quat(ro.rotation)), 1e-12) << name;
    if (rj->type == urdf::Joint::FIXED) continue;
    ++movable;
    EXPECT_LT((Vec(oj->axis) - Vec(rj->axis)).norm(), 1e-12) << name;
    ASSERT_NE(oj->limits, nullptr) << name;
    EXPECT_DOUBLE_EQ(oj->limits->lower, rj->limits->lower) << name;
    EXPECT_DOUBLE_EQ(oj->limits->upper, rj->limits->upper) << name;
    EXPECT_DOUBLE_EQ(oj->limits->velocity, rj->limits->velocity) << name;
    EXPECT_DOUBLE_EQ(oj->limits->effort, rj->limits->effort) << name;
  }
  EXPECT_EQ(movable, GetParam().dof);
  for (const auto& [name, rl] : ref->links_) {
    const urdf::LinkConstSharedPtr ol = own->getLink(name);
    ASSERT_NE(ol, nullptr) << name;
    ASSERT_EQ(ol->inertial == nullptr, rl->inertial == nullptr) << name;
    if (rl->inertial == nullptr) continue;
    const urdf::Inertial& a = *ol->inertial;
    const urdf::Inertial& b = *rl->inertial;
    EXPECT_DOUBLE_EQ(a.mass, b.mass) << name;
    EXPECT_LT((Vec(a.origin.position) - Vec(b.origin.position)).norm(), 1e-15) << name;
    EXPECT_LT(Quat(a.origin.rotation).angularDistance(Quat(b.origin.rotation)), 1e-12) << name;
    for (auto [x, y] : {std::pair{a.ixx, b.ixx},
                        {a.ixy, b.ixy},
                        {a.ixz, b.ixz},
                        {a.iyy, b.iyy},
                        {a.iyz, b.iyz},
                        {a.izz, b.izz}}) {
      EXPECT_DOUBLE_EQ(x, y) << name;
    }
  }

  // FK of every link and the CoM, both files through the same loader in robot.yaml's q order,
  // random configurations within the limits and random root poses.
  const RobotDescription robot = LoadRobotDescription(Dir() / "robot.yaml");
  RobotModelOptions options;
  options.joint_order = robot.joint_names;
  const RobotModel own_model = RobotModel::FromUrdfFile(own_path.string(), options);
  const RobotModel ref_model = RobotModel::FromUrdfFile(ref_path.string(), options);
  EXPECT_DOUBLE_EQ(own_model.total_mass(), ref_model.total_mass());
  RobotData<double> own_data(own_model), ref_data(ref_model);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d p_WR(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d R_WR =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    Eigen::VectorXd q(own_model.num_q());
    for (int i = 0; i < own_model.num_q(); ++i) {
      const RobotModel::Joint& j = own_model.joint(i);
      q(i) = j.lower + 0.5 * (u(rng) + 1.0) * (j.upper - j.lower);
    }
    ForwardKinematics(own_model, p_WR, R_WR, q, &own_data);
    ForwardKinematics(ref_model, p_WR, R_WR, q, &ref_data);
    for (const std::string& link : ref_links) {
      const Pose<double> a = FramePose(own_model, own_data, own_model.FrameIndex(link));
      const Pose<double> b = FramePose(ref_model, ref_data, ref_model.FrameIndex(link));
      worst = std::max({worst, (a.p - b.p).norm(), (a.R - b.R).cwiseAbs().maxCoeff()});
    }
    worst = std::max(
        worst, (CenterOfMass(own_model, own_data) - CenterOfMass(ref_model, ref_data)).norm());
  }
  EXPECT_LT(worst, 1e-12);
}

// robot.yaml: every movable joint once; at q = 0 the soles are level, mirror images, below the
// root; the keypoint map loads (every name resolved) and gives each chain a plausible scale
// for the neutral SMPL-X skeleton, the same on both sides.
TEST_P(RobotCatalogTest, DescriptionAndMapLoad) {
  const RobotDescription robot = LoadRobotDescription(Dir() / "robot.yaml");
  EXPECT_EQ(robot.model.num_q(), GetParam().dof);
  ASSERT_EQ(robot.feet.size(), 2u);
  RobotData<double> data(robot.model);
  ForwardKinematics(robot.model, Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity().eval(),
                    Eigen::VectorXd::Zero(robot.model.num_q()).eval(), &data);
  const FootDescription& left = robot.foot("left");
  const FootDescription& right = robot.foot("right");
  for (const FootDescription* foot : {&left, &right}) {
    const double z = data.p_WP[foot->toe].z();
    EXPECT_LT(z, -0.5) << foot->name;
    for (int c : foot->contact_points) EXPECT_NEAR(data.p_WP[c].z(), z, 1e-9) << foot->name;
    EXPECT_GT(data.p_WP[foot->toe].x(), data.p_WP[foot->heel].x()) << foot->name;
  }
  EXPECT_GT(data.p_WP[left.toe].y(), 0.05);
  EXPECT_NEAR(data.p_WP[left.toe].y(), -data.p_WP[right.toe].y(), 1e-3);

  const KeypointMap map =
      KeypointMap::Load(SourceDir() / "configs/keypoint_maps" / GetParam().map, robot);
  const MetricPointSets& sets = map.metrics();
  EXPECT_FALSE(sets.g_mpjpe.empty());
  EXPECT_EQ(sets.align.size(), sets.energy.size());
  const HumanScaling s = ComputeHumanScaling(map, SmplxSkeleton::Neutral());
  ASSERT_EQ(s.chains.size(), 4u);
  for (const ChainScale& c : s.chains) {
    EXPECT_GT(c.scale, 0.4) << c.name;
    EXPECT_LT(c.scale, 1.2) << c.name;
  }
  EXPECT_NEAR(s.chains[0].scale, s.chains[1].scale, 0.05 * s.chains[0].scale);
  EXPECT_NEAR(s.chains[2].scale, s.chains[3].scale, 0.05 * s.chains[2].scale);
}

const std::vector<std::string> kUnitree = With(
    kBsd3, {"Copyright (c) 2016-2022 HangZhou YuShu TECHNOLOGY CO.,LTD. (\"Unitree Robotics\")",
            "unitreerobotics/unitree_ros"});

INSTANTIATE_TEST_SUITE_P(
    Robots, RobotCatalogTest,
    ::testing::Values(
        RobotCase{"unitree_g1_29dof", "g1_29dof.urdf", "unitree_g1/g1_29dof.urdf", "g1_smplx.yaml",
                  29, With(kUnitree, {"robots/g1_description/g1_29dof_rev_1_0.urdf"})},
        RobotCase{"unitree_h1", "h1.urdf", "unitree_h1/h1.urdf", "h1_smplx.yaml", 19,
                  With(kUnitree, {"robots/h1_description/urdf/h1.urdf"})},
        RobotCase{"booster_t1", "t1_29dof.urdf", "booster_t1/T1_29dof.urdf", "t1_smplx.yaml", 29,
                  With(kBsd3, {"Copyright (c) 2025, BoosterRobotics",
                               "BoosterRobotics/booster_assets", "robots/T1/T1_29dof.urdf"})}),
    [](const ::testing::TestParamInfo<RobotCase>& info) { return std::string(info.param.folder); });

// The H1's support polygon (its balance, filters/balance.h) is its robot.yaml sole contact
// points; they must be the corners of the bottom face of the foot collision box Unitree's URDF
// gives each ankle link (0.28 x 0.03 x 0.024 m: the published H1 foot is that narrow; the
// unitree_ros MJCF collides with the ankle mesh, which is not shipped, so the URDF's box is the
// figure to check against).
TEST(H1SoleTest, ContactPointsAreTheCornersOfTheMakersFootBox) {
  const std::filesystem::path ref_path = SharedDir() / "robots/unitree_h1/h1.urdf";
  if (SharedDir().empty() || !std::filesystem::exists(ref_path)) GTEST_SKIP() << "no " << ref_path;
  const urdf::ModelInterfaceSharedPtr ref = urdf::parseURDF(ReadTextFile(ref_path));
  ASSERT_NE(ref, nullptr);
  const RobotDescription h1 =
      LoadRobotDescription(SourceDir() / "configs/robots/unitree_h1/robot.yaml");
  for (const FootDescription& foot : h1.feet) {
    SCOPED_TRACE(foot.name);
    const int body = h1.model.point(foot.contact_points.front()).body;
    const std::string& link = h1.model.bodies().at(static_cast<size_t>(body)).link;
    const urdf::LinkConstSharedPtr ref_link = ref->getLink(link);
    ASSERT_NE(ref_link, nullptr) << link;
    ASSERT_NE(ref_link->collision, nullptr) << link;
    ASSERT_EQ(ref_link->collision->geometry->type, urdf::Geometry::BOX) << link;
    const auto& box = static_cast<const urdf::Box&>(*ref_link->collision->geometry);
    const urdf::Pose& X_LBox = ref_link->collision->origin;
    ASSERT_LT(Quat(X_LBox.rotation).angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
    const Eigen::Vector3d c = Vec(X_LBox.position), half = 0.5 * Vec(box.dim);
    std::set<std::pair<int, int>> corners;  // (sign x, sign y) of each contact point
    ASSERT_EQ(foot.contact_points.size(), 4u);
    for (int pt : foot.contact_points) {
      const RobotModel::Point& p = h1.model.point(pt);
      EXPECT_EQ(p.body, body);
      const Eigen::Vector3d d = p.p_BP - c;
      EXPECT_NEAR(d.z(), -half.z(), 1e-9);  // on the bottom face
      EXPECT_NEAR(std::abs(d.x()), half.x(), 1e-9);
      EXPECT_NEAR(std::abs(d.y()), half.y(), 1e-9);
      corners.insert({d.x() > 0 ? 1 : -1, d.y() > 0 ? 1 : -1});
    }
    EXPECT_EQ(corners.size(), 4u);  // all four corners, each once
    EXPECT_NEAR(2 * half.y(), 0.03, 1e-12);
  }
}

}  // namespace
}  // namespace ikeer::retarget
