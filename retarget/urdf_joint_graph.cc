#include "retarget/urdf_joint_graph.h"

#include <tinyxml.h>

#include <map>
#include <vector>

#include "io/error.h"

namespace ikeer::retarget {

void CheckUrdfJointGraph(const std::string& urdf_xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(urdf_xml.c_str());
  if (doc.Error()) return;  // urdfdom reports malformed XML itself
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  // Every joint is an edge parent -> child (all of them: urdfdom links a second parent too).
  struct Edge {
    std::string joint, child;
  };
  std::map<std::string, std::vector<Edge>> children;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* name = j->Attribute("name");
    const char* p = parent ? parent->Attribute("link") : nullptr;
    const char* c = child ? child->Attribute("link") : nullptr;
    if (p == nullptr || c == nullptr) continue;  // urdfdom reports incomplete joints
    children[p].push_back({name ? name : "", c});
  }
  // Depth-first search for a back edge, iteratively (a hostile file may be a long chain).
  enum class Mark { kNew, kOpen, kDone };
  std::map<std::string, Mark> mark;
  for (const auto& [root, unused] : children) {
    if (mark[root] != Mark::kNew) continue;
    struct Frame {
      std::string link;
      size_t next = 0;
    };
    std::vector<Frame> stack{{root, 0}};
    mark[root] = Mark::kOpen;
    while (!stack.empty()) {
      Frame& f = stack.back();
      const auto it = children.find(f.link);
      if (it == children.end() || f.next >= it->second.size()) {
        mark[f.link] = Mark::kDone;
        stack.pop_back();
        continue;
      }
      const Edge& e = it->second[f.next++];
      Mark& m = mark[e.child];
      if (m == Mark::kOpen) {
        throw Error("URDF " + source + ": joint '" + e.joint + "' (parent link '" + f.link +
                    "', child link '" + e.child +
                    "') closes a loop in the link tree; a URDF must be a tree");
      }
      if (m == Mark::kNew) {
        m = Mark::kOpen;
        stack.push_back({e.child, 0});
      }
    }
  }
}

}  // namespace ikeer::retarget
