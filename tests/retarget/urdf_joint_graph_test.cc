// The URDF loop check that runs before urdfdom (retarget/urdf_joint_graph.h): loops are refused
// with the joint named (urdfdom would leak the cyclic tree: the robot fuzz target's finding),
// trees — the project's G1 included — pass.
#include "retarget/urdf_joint_graph.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/test_util.h"
#include "io/error.h"
#include "retarget/robot_model.h"

namespace ikeer::retarget {
namespace {

using ::testing::HasSubstr;

std::string Urdf(const std::string& joints) {
  return "<robot name=\"r\"><link name=\"base\"/><link name=\"a\"/><link name=\"b\"/>" + joints +
         "</robot>";
}
std::string Joint(const std::string& name, const std::string& parent, const std::string& child) {
  return "<joint name=\"" + name + "\" type=\"fixed\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/></joint>";
}

std::string ErrorOf(const std::string& xml) {
  try {
    CheckUrdfJointGraph(xml, "r.urdf");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(UrdfJointGraph, ALinkThatIsItsOwnParentIsRefusedNamingTheJoint) {
  const std::string e = ErrorOf(Urdf(Joint("j2", "a", "a")));
  EXPECT_THAT(e, HasSubstr("r.urdf"));
  EXPECT_THAT(e, HasSubstr("joint 'j2'"));
  EXPECT_THAT(e, HasSubstr("closes a loop"));
}

TEST(UrdfJointGraph, ALoopThroughASecondParentIsRefused) {
  // `a` already has a parent (base); j2 makes it its own parent anyway (the fuzzer's input),
  // and j3/j4 close a -> b -> a through a second parent of `a`.
  EXPECT_THAT(ErrorOf(Urdf(Joint("j1", "base", "a") + Joint("j2", "a", "a"))),
              HasSubstr("joint 'j2'"));
  EXPECT_THAT(
      ErrorOf(Urdf(Joint("j1", "base", "a") + Joint("j3", "a", "b") + Joint("j4", "b", "a"))),
      HasSubstr("closes a loop"));
}

TEST(UrdfJointGraph, ALongerLoopIsRefused) {
  EXPECT_THAT(ErrorOf(Urdf(Joint("j1", "a", "b") + Joint("j2", "b", "a"))),
              HasSubstr("closes a loop"));
  // Through RobotModel too, before urdfdom is called.
  EXPECT_THROW(
      RobotModel::FromUrdfString(Urdf(Joint("j1", "a", "b") + Joint("j2", "b", "a")), "r.urdf"),
      Error);
}

TEST(UrdfJointGraph, TreesPassAndMalformedXmlIsLeftToUrdfdom) {
  EXPECT_EQ(ErrorOf(Urdf(Joint("j1", "base", "a") + Joint("j2", "a", "b"))), "");
  EXPECT_EQ(ErrorOf(Urdf(Joint("j1", "base", "a") + Joint("j2", "base", "b"))), "");
  EXPECT_EQ(ErrorOf("<robot><joint"), "");
  const std::string g1 =
      testing::ReadTextFile(testing::SourceDir() / "configs/robots/unitree_g1_29dof/g1_29dof.urdf");
  EXPECT_EQ(ErrorOf(g1), "");
}

}  // namespace
}  // namespace ikeer::retarget
