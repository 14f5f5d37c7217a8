// Fuzz target: a robot description (retarget/robot_description.h LoadRobotDescription) — the
// robot.yaml reader, urdfdom's URDF parser and RobotModel's tree building — and its collision
// capsules (retarget/collision_model.h), then FK and the capsule distances at the zero pose.
// Input layout: robot.yaml, a line `#==urdf==`, the URDF, a line `#==collision==`, the
// capsules file; they are written as robot.yaml, robot.urdf and collision.yaml in one folder,
// which the seeds' robot.yaml names (tests/fuzz/make_corpus.py).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "retarget/collision_model.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer;
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts = fuzz::SplitSections(input, "#==urdf==");
  std::string_view yaml = parts[0], urdf, collision;
  if (parts.size() > 1) {
    std::vector<std::string_view> rest = fuzz::SplitSections(parts[1], "#==collision==");
    urdf = rest[0];
    if (rest.size() > 1) collision = rest[1];
  }
  const std::filesystem::path robot_yaml = fuzz::WriteScratch("robot.yaml", yaml);
  fuzz::WriteScratch("robot.urdf", urdf);
  fuzz::WriteScratch("collision.yaml", collision);
  IKEER_FUZZ_EXPECT_ERROR({
    const retarget::RobotDescription robot = retarget::LoadRobotDescription(robot_yaml);
    (void)retarget::RobotDescriptionHash(robot);
    retarget::RobotData<double> fk(robot.model);
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(robot.model.num_q());
    retarget::ForwardKinematics(robot.model, Eigen::Vector3d::Zero().eval(),
                                Eigen::Matrix3d::Identity().eval(), q, &fk);
    if (!robot.collision_path.empty()) {
      const retarget::CollisionModel capsules =
          retarget::CollisionModel::Load(robot.collision_path, robot.model);
      (void)capsules.Deepest(fk);
    }
  });
  return 0;
}
