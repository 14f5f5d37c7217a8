// The order in which simulators that load the robot's URDF / MJCF number its bodies and joints,
// which the tracking exports must follow (mjlab and BeyondMimic index their motion files' body
// and joint axes by the simulator's own order).
//
// MuJoCo builds its body tree from a URDF depth-first, visiting a link's children in the
// document order of the <joint> elements that attach them (mujoco src/xml/xml_urdf.cc), and
// fuses links attached by fixed joints into their parent; MJCF files converted from a URDF, such
// as Unitree's g1_29dof.xml that mjlab's G1 uses, keep that order. The bodies are then the root
// link and every link moved by a revolute joint — exactly ikeer's RobotModel bodies — and the
// joints follow their bodies. For the G1 this is also the SDK motor order (robot.yaml `joints`),
// but not for every robot, so nothing here assumes it.
#pragma once

#include <string>
#include <vector>

namespace ikeer::retarget {
struct RobotDescription;
}

namespace ikeer::curation {

struct ModelOrder {
  std::vector<int> bodies;  // RobotModel body indices in simulator order; bodies[0] = root (0)
  std::vector<int> joints;  // q indices in simulator order (the joint of bodies[1..])
  std::vector<std::string> body_names;   // the bodies' URDF links, in that order
  std::vector<std::string> joint_names;  // the joints' names, in that order
};

// Reads the description's URDF again (urdfdom does not keep document order) and walks it.
// Throws Error naming the URDF when it cannot be read or does not match the model.
ModelOrder SimulatorModelOrder(const retarget::RobotDescription& robot);

}  // namespace ikeer::curation
