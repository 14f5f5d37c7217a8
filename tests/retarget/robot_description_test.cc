// The project's G1 description (configs/robots/unitree_g1_29dof) and the robot.yaml loader: the
// SDK joint order, the declared points and feet, and the errors for broken inputs. (Every
// robot's URDF against its maker's file: robot_catalog_test.cc.)
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::ScratchDir;
using ikeer::testing::SourceDir;
using ikeer::testing::WriteTextFile;

std::filesystem::path G1Dir() { return SourceDir() / "configs/robots/unitree_g1_29dof"; }

// Unitree's SDK motor order 0-28, written out independently of robot.yaml.
const std::vector<std::string>& SdkOrder() {
  static const std::vector<std::string> order = [] {
    std::vector<std::string> names;
    for (const char* side : {"left", "right"}) {
      for (const char* j :
           {"hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll"}) {
        names.push_back(std::string(side) + "_" + j + "_joint");
      }
    }
    for (const char* j : {"yaw", "roll", "pitch"})
      names.push_back(std::string("waist_") + j + "_joint");
    for (const char* side : {"left", "right"}) {
      for (const char* j : {"shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow",
                            "wrist_roll", "wrist_pitch", "wrist_yaw"}) {
        names.push_back(std::string(side) + "_" + j + "_joint");
      }
    }
    return names;
  }();
  return order;
}

void ExpectErrorMentions(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no Error thrown";
  } catch (const Error& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message lacks '" << part << "': " << e.what();
    }
  }
}

TEST(RobotDescriptionTest, LoadsG1InSdkOrder) {
  const RobotDescription g1 = LoadRobotDescription(G1Dir() / "robot.yaml");
  EXPECT_EQ(g1.name, "unitree_g1_29dof");
  EXPECT_EQ(g1.root_link, "pelvis");
  EXPECT_EQ(g1.joint_names, SdkOrder());
  const RobotModel& model = g1.model;
  ASSERT_EQ(model.num_q(), 29);
  EXPECT_EQ(model.joint_names(), SdkOrder());
  EXPECT_EQ(model.root_link(), "pelvis");
  EXPECT_EQ(model.num_bodies(), 30);
  for (int b = 1; b < model.num_bodies(); ++b) {
    EXPECT_LT(model.body(b).parent, b) << "bodies not in topological order at " << b;
    EXPECT_EQ(model.joint(model.body(b).q_index).body, b);
  }
  // Every URDF link is a frame.
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(ReadTextFile(g1.urdf_path));
  ASSERT_NE(urdf, nullptr);
  EXPECT_EQ(model.num_frames(), static_cast<int>(urdf->links_.size()));
  for (const char* frame :
       {"pelvis", "pelvis_contour_link", "imu_in_pelvis", "torso_link", "imu_in_torso", "head_link",
        "logo_link", "d435_link", "mid360_link", "left_rubber_hand", "right_rubber_hand"}) {
    EXPECT_TRUE(model.HasFrame(frame)) << frame;
  }
  for (const char* point : {"left_toe", "left_heel", "right_toe", "right_heel", "left_hand_center",
                            "right_hand_center"}) {
    EXPECT_TRUE(model.HasPoint(point)) << point;
  }
  ASSERT_EQ(g1.feet.size(), 2u);
  for (const char* side : {"left", "right"}) {
    const FootDescription& foot = g1.foot(side);
    EXPECT_EQ(foot.link, std::string(side) + "_ankle_roll_link");
    EXPECT_EQ(model.point(foot.toe).name, std::string(side) + "_toe");
    EXPECT_EQ(model.point(foot.heel).name, std::string(side) + "_heel");
    EXPECT_EQ(foot.contact_points.size(), 4u);
  }
  ExpectErrorMentions([&] { g1.foot("middle"); }, {"'middle'", "robot.yaml"});
}

// The URDF against Unitree's published file and the NOTICE: robot_catalog_test.cc (every robot).

// At q = 0 with the pelvis at the origin, the G1 stands straight: both soles flat, 0.7-0.8 m
// below the pelvis, mirror images of each other; the hands hang beside the body.
TEST(RobotDescriptionTest, ZeroConfigurationStandsOnFlatFeet) {
  const RobotDescription g1 = LoadRobotDescription(G1Dir() / "robot.yaml");
  const RobotModel& model = g1.model;
  RobotData<double> data(model);
  ForwardKinematics(model, Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity().eval(),
                    Eigen::VectorXd::Zero(29).eval(), &data);
  for (const FootDescription& foot : g1.feet) {
    const double sole_z = data.p_WP[foot.toe].z();
    EXPECT_GT(-sole_z, 0.7) << foot.name;
    EXPECT_LT(-sole_z, 0.8) << foot.name;
    EXPECT_NEAR(data.p_WP[foot.heel].z(), sole_z, 1e-9) << foot.name;
    for (int c : foot.contact_points) EXPECT_NEAR(data.p_WP[c].z(), sole_z, 1e-9) << foot.name;
    EXPECT_GT(data.p_WP[foot.toe].x(), data.p_WP[foot.heel].x()) << "toe ahead of heel";
  }
  const Eigen::Vector3d l = data.p_WP[g1.foot("left").toe];
  const Eigen::Vector3d r = data.p_WP[g1.foot("right").toe];
  EXPECT_GT(l.y(), 0.05);
  EXPECT_NEAR(l.y(), -r.y(), 1e-6);
  EXPECT_NEAR(l.x(), r.x(), 1e-6);
  EXPECT_NEAR(l.z(), r.z(), 1e-6);
  const Eigen::Vector3d hl = data.p_WP[model.PointIndex("left_hand_center")];
  const Eigen::Vector3d hr = data.p_WP[model.PointIndex("right_hand_center")];
  EXPECT_GT(hl.y(), 0.1);
  EXPECT_LT(hr.y(), -0.1);
  EXPECT_LT(hl.z(), 0.3);  // well below the shoulders (torso + 0.25 m)
  // Total mass: the sum of the URDF link masses (about 33 kg for the G1 without its hands).
  EXPECT_GT(model.total_mass(), 30.0);
  EXPECT_LT(model.total_mass(), 40.0);
}

// A robot.yaml fixture in a scratch folder; `edit` rewrites the G1's file text.
std::filesystem::path WriteYaml(const ScratchDir& dir, std::string text) {
  const std::string absolute_urdf = (G1Dir() / "g1_29dof.urdf").string();
  const std::string from = "urdf: g1_29dof.urdf";
  const size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), "urdf: " + absolute_urdf);
  const std::filesystem::path path = dir / "robot.yaml";
  WriteTextFile(path, text);
  return path;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// (4) Broken inputs give an Error naming the file and the name at fault.
TEST(RobotDescriptionTest, ErrorsNameFileAndCulprit) {
  const ScratchDir dir("robot_description");
  const std::string yaml = ReadTextFile(G1Dir() / "robot.yaml");
  const std::string urdf = ReadTextFile(G1Dir() / "g1_29dof.urdf");

  // The fixture mechanism works: the unedited copy loads.
  EXPECT_NO_THROW(LoadRobotDescription(WriteYaml(dir, yaml)));

  // A joint the robot lacks.
  {
    const auto path = WriteYaml(dir, Replace(yaml, "- left_knee_joint ", "- left_knee_jiont "));
    ExpectErrorMentions([&] { LoadRobotDescription(path); },
                        {path.string(), "'left_knee_jiont'", "g1_29dof.urdf"});
  }
  // A movable joint left out of the order.
  {
    const auto path = WriteYaml(dir, Replace(yaml, "  - waist_roll_joint", "#"));
    ExpectErrorMentions([&] { LoadRobotDescription(path); }, {path.string(), "'waist_roll_joint'"});
  }
  // A point on a link the robot lacks.
  {
    const auto path =
        WriteYaml(dir, Replace(yaml, "{link: left_rubber_hand,", "{link: left_rubber_glove,"));
    ExpectErrorMentions([&] { LoadRobotDescription(path); },
                        {path.string(), "'left_rubber_glove'", "'left_hand_center'"});
  }
  // A root that is not the URDF's root.
  {
    const auto path = WriteYaml(dir, Replace(yaml, "root_link: pelvis", "root_link: torso_link"));
    ExpectErrorMentions([&] { LoadRobotDescription(path); }, {path.string(), "'torso_link'"});
  }
  // An unknown key (a typo) is not silently ignored.
  {
    const auto path =
        WriteYaml(dir, Replace(yaml, "root_link: pelvis", "root_link: pelvis\nrot: 1"));
    ExpectErrorMentions([&] { LoadRobotDescription(path); }, {path.string(), "rot", "unknown key"});
  }
  // A foot naming an undeclared point, and one naming a point on another link.
  {
    const auto path = WriteYaml(dir, Replace(yaml, "toe: right_toe", "toe: right_big_toe"));
    ExpectErrorMentions([&] { LoadRobotDescription(path); },
                        {path.string(), "feet.right.toe", "'right_big_toe'"});
    const auto path2 = WriteYaml(dir, Replace(yaml, "heel: right_heel", "heel: left_heel"));
    ExpectErrorMentions([&] { LoadRobotDescription(path2); },
                        {path2.string(), "feet.right.heel", "'left_heel'"});
  }
  // A point with two coordinates.
  {
    const auto path = WriteYaml(dir, Replace(yaml, "p: [0.12, 0.0, -0.035]}", "p: [0.12, 0.0]}"));
    ExpectErrorMentions([&] { LoadRobotDescription(path); }, {path.string(), "points.left_toe.p"});
  }
  // A malformed URDF (truncated XML), directly and through robot.yaml.
  {
    const std::filesystem::path bad_urdf = dir / "broken.urdf";
    WriteTextFile(bad_urdf, urdf.substr(0, urdf.size() / 2));
    ExpectErrorMentions([&] { RobotModel::FromUrdfFile(bad_urdf.string()); },
                        {bad_urdf.string(), "cannot parse"});
    const std::filesystem::path yaml_path = dir / "robot.yaml";
    WriteTextFile(yaml_path, Replace(yaml, "urdf: g1_29dof.urdf", "urdf: broken.urdf"));
    ExpectErrorMentions([&] { LoadRobotDescription(yaml_path); },
                        {yaml_path.string(), bad_urdf.string()});
  }
  // A URDF whose joint points to a link that does not exist.
  {
    const std::filesystem::path bad_urdf = dir / "dangling.urdf";
    WriteTextFile(bad_urdf, Replace(urdf, "<child link=\"left_knee_link\"/>",
                                    "<child link=\"left_kneee_link\"/>"));
    ExpectErrorMentions([&] { RobotModel::FromUrdfFile(bad_urdf.string()); },
                        {bad_urdf.string(), "left_kneee_link"});
  }
  // Unsupported joint type, missing files.
  {
    const std::filesystem::path bad_urdf = dir / "prismatic.urdf";
    WriteTextFile(bad_urdf, Replace(urdf, "<joint name=\"waist_yaw_joint\" type=\"revolute\">",
                                    "<joint name=\"waist_yaw_joint\" type=\"prismatic\">"));
    ExpectErrorMentions([&] { RobotModel::FromUrdfFile(bad_urdf.string()); },
                        {bad_urdf.string(), "'waist_yaw_joint'", "prismatic"});
    ExpectErrorMentions([&] { RobotModel::FromUrdfFile((dir / "missing.urdf").string()); },
                        {"missing.urdf"});
    ExpectErrorMentions([&] { LoadRobotDescription(dir / "missing.yaml"); }, {"missing.yaml"});
  }
}

}  // namespace
}  // namespace ikeer::retarget
