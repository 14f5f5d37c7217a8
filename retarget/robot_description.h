// A robot as configured for ikeer: robot.yaml (name, URDF, root link, the joint order that
// defines q, named points, feet) loaded together with its RobotModel.
//
//   const RobotDescription g1 =
//       LoadRobotDescription("configs/robots/unitree_g1_29dof/robot.yaml");
//   g1.model.num_q();                          // 29, in the order of robot.yaml `joints`
//   const FootDescription& left = g1.foot("left");
//   const int toe = left.toe;                  // point index: data.p_WP[toe] after FK
//
// robot.yaml keys (unknown keys are errors, so a typo never silently drops a setting):
//   name:       robot name (string)
//   urdf:       URDF path, relative to robot.yaml's folder
//   root_link:  the floating-base link (must be the URDF's root)
//   joints:     every movable joint, once; this order is the order of q
//   points:     {<point>: {link: <urdf link>, p: [x, y, z]}}  (metres, in the link's frame)
//   feet:       {<foot>: {link: <urdf link>, toe: <point>, heel: <point>,
//                         contact_points: [<point>, ...]}}     (points on that link)
//   collision:  optional; the self-collision capsules (retarget/collision_model.h), relative to
//               robot.yaml's folder. Only its path is kept here: the file is read (and a
//               missing one reported) by the filters that use it.
// Every Error names the robot.yaml path and the key or name at fault (and the URDF path when
// the URDF is the problem).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "retarget/robot_model.h"

namespace ikeer::retarget {

struct FootDescription {
  std::string name;  // key under `feet`, e.g. "left"
  std::string link;  // URDF link of the foot
  int frame = -1;    // model frame index of `link`
  int toe = -1;      // model point indices
  int heel = -1;
  std::vector<int> contact_points;  // the sole's contact points, in the configured order
};

struct RobotDescription {
  std::string name;
  std::filesystem::path yaml_path;
  std::filesystem::path urdf_path;  // resolved against yaml_path's folder
  // The `collision` file, resolved against yaml_path's folder; empty when robot.yaml has none.
  std::filesystem::path collision_path;
  std::string root_link;
  std::vector<std::string> joint_names;  // q order
  std::vector<NamedPoint> points;        // as declared (the model carries them too)
  std::vector<FootDescription> feet;     // in file order
  RobotModel model;

  // The foot called `name`; throws Error naming it and the robot.yaml.
  const FootDescription& foot(const std::string& name) const;
};

RobotDescription LoadRobotDescription(const std::filesystem::path& robot_yaml);

// SHA-256 over the description's files (robot.yaml, the URDF, the collision capsules when
// declared): a run's robot identity (run.json) and the key of robot-derived caches such as the
// reachability maps. Throws Error if a file cannot be read.
std::string RobotDescriptionHash(const RobotDescription& robot);

}  // namespace ikeer::retarget
