#include "curation/exports/model_order.h"

#include <tinyxml.h>

#include <fstream>
#include <map>
#include <sstream>

#include "io/error.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {

ModelOrder SimulatorModelOrder(const retarget::RobotDescription& robot) {
  const retarget::RobotModel& model = robot.model;
  const std::string path = robot.urdf_path.string();
  std::ifstream in(robot.urdf_path, std::ios::binary);
  Check(static_cast<bool>(in), "URDF " + path + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  TiXmlDocument doc;
  doc.Parse(text.str().c_str());
  Check(!doc.Error(), "URDF " + path + ": " + doc.ErrorDesc());
  const TiXmlElement* root = doc.FirstChildElement("robot");
  Check(root != nullptr, "URDF " + path + ": no <robot> element");

  // Children of each link in <joint> document order.
  std::map<std::string, std::vector<std::string>> children;
  for (const TiXmlElement* j = root->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const TiXmlElement* parent = j->FirstChildElement("parent");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    const char* name = j->Attribute("name");
    Check(parent_link && child_link,
          "URDF " + path + ": joint '" + (name ? name : "?") + "' lacks a parent or child link");
    children[parent_link].push_back(child_link);
  }

  // A link that is a body's own link (not one folded into a body by a fixed joint).
  std::map<std::string, int> body_of_link;
  for (int b = 0; b < model.num_bodies(); ++b) body_of_link[model.body(b).link] = b;

  ModelOrder order;
  std::vector<std::string> stack = {model.root_link()};
  while (!stack.empty()) {  // depth-first, pre-order, children in document order
    const std::string link = stack.back();
    stack.pop_back();
    if (auto it = body_of_link.find(link); it != body_of_link.end()) {
      order.bodies.push_back(it->second);
      order.body_names.push_back(link);
      const retarget::RobotModel::Body& body = model.body(it->second);
      if (body.q_index >= 0) {
        order.joints.push_back(body.q_index);
        order.joint_names.push_back(body.joint);
      }
    }
    if (auto it = children.find(link); it != children.end()) {
      for (auto c = it->second.rbegin(); c != it->second.rend(); ++c) stack.push_back(*c);
    }
  }
  Check(static_cast<int>(order.bodies.size()) == model.num_bodies() &&
            static_cast<int>(order.joints.size()) == model.num_q() && !order.bodies.empty() &&
            order.bodies.front() == 0,
        "URDF " + path + ": its link tree does not match the robot model (" +
            std::to_string(order.bodies.size()) + " of " + std::to_string(model.num_bodies()) +
            " bodies reached from the root '" + model.root_link() + "')");
  return order;
}

}  // namespace ikeer::curation
