// A check of a URDF's joint graph made before urdfdom sees the file.
//
// urdfdom (urdf::parseURDF) links every child link to its parent with shared_ptr before it
// looks for the root; a joint that closes a loop (a link that is its own parent, or a chain
// a -> b -> a) makes a reference cycle that its error path ("no root link", "two root links")
// can never free — found by the robot fuzz target as a leak on every such file. A loop is also
// no kinematic tree ikeer could use, so it is refused here, naming the joint and the links.
#pragma once

#include <string>

namespace ikeer::retarget {

// Throws Error "URDF <source>: joint '<j>' ... closes a loop ..." when the joints' parent/child
// links contain a cycle. Files that are not well-formed XML are left to urdfdom to report.
void CheckUrdfJointGraph(const std::string& urdf_xml, const std::string& source);

}  // namespace ikeer::retarget
