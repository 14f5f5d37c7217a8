#include "retarget/robot_description.h"

#include <yaml-cpp/yaml.h>

#include <set>
#include <unordered_set>

#include "io/error.h"
#include "io/hash.h"
#include "retarget/yaml_file_reader.h"

namespace ikeer::retarget {
namespace {

// Every failure reads "robot description <file>: <key>: <problem>".
class YamlReader : public YamlFileReader {
 public:
  explicit YamlReader(std::filesystem::path path)
      : YamlFileReader(std::move(path), "robot description") {}
};

}  // namespace

const FootDescription& RobotDescription::foot(const std::string& foot_name) const {
  for (const FootDescription& f : feet) {
    if (f.name == foot_name) return f;
  }
  throw Error("robot description " + yaml_path.string() + ": no foot '" + foot_name +
              "' under feet");
}

RobotDescription LoadRobotDescription(const std::filesystem::path& robot_yaml) {
  const YamlReader reader(robot_yaml);
  const YAML::Node root = reader.Load();
  if (!root.IsMap()) reader.Fail("(top level)", "must be a mapping");
  reader.CheckKeys(root, "",
                   {"name", "urdf", "root_link", "joints", "points", "feet", "collision"});

  RobotDescription d;
  d.yaml_path = robot_yaml;
  d.name = reader.String(reader.Require(root, "", "name"), "name");
  const std::filesystem::path urdf = reader.String(reader.Require(root, "", "urdf"), "urdf");
  d.urdf_path = urdf.is_absolute() ? urdf : robot_yaml.parent_path() / urdf;
  d.root_link = reader.String(reader.Require(root, "", "root_link"), "root_link");
  if (const YAML::Node collision = root["collision"]) {
    const std::filesystem::path file = reader.String(collision, "collision");
    // Only resolved here: the filters that read it name the file when it is missing or bad.
    d.collision_path = file.is_absolute() ? file : robot_yaml.parent_path() / file;
  }
  d.joint_names = reader.StringList(reader.Require(root, "", "joints"), "joints");
  if (d.joint_names.empty()) reader.Fail("joints", "must list the robot's movable joints");

  if (const YAML::Node points = root["points"]) {
    if (!points.IsMap()) reader.Fail("points", "must be a mapping of point name -> {link, p}");
    for (const auto& entry : points) {
      const std::string name = reader.Key(entry.first, "points");
      const std::string key = "points." + name;
      reader.CheckKeys(entry.second, key, {"link", "p"});
      NamedPoint p;
      p.name = name;
      p.link = reader.String(reader.Require(entry.second, key, "link"), key + ".link");
      p.p_LP = reader.Vector3(reader.Require(entry.second, key, "p"), key + ".p");
      d.points.push_back(p);
    }
  }

  RobotModelOptions options;
  options.joint_order = d.joint_names;
  options.root_link = d.root_link;
  options.points = d.points;
  try {
    d.model = RobotModel::FromUrdfFile(d.urdf_path.string(), options);
  } catch (const Error& e) {
    // The model's message names the URDF and the element; say which robot.yaml asked for it.
    throw Error("robot description " + robot_yaml.string() + ": " + e.what());
  }

  if (const YAML::Node feet = root["feet"]) {
    if (!feet.IsMap()) reader.Fail("feet", "must be a mapping of foot name -> {link, ...}");
    for (const auto& entry : feet) {
      FootDescription foot;
      foot.name = reader.Key(entry.first, "feet");
      const std::string key = "feet." + foot.name;
      reader.CheckKeys(entry.second, key, {"link", "toe", "heel", "contact_points"});
      foot.link = reader.String(reader.Require(entry.second, key, "link"), key + ".link");
      if (!d.model.HasFrame(foot.link)) {
        reader.Fail(key + ".link",
                    "link '" + foot.link + "' is not in URDF " + d.urdf_path.string());
      }
      foot.frame = d.model.FrameIndex(foot.link);
      const int foot_body = d.model.frame(foot.frame).body;
      // Each named point must exist and ride on the foot's body (a typo'd link is caught).
      auto point_on_foot = [&](const std::string& point_key, const std::string& point) {
        if (!d.model.HasPoint(point)) {
          reader.Fail(point_key, "point '" + point + "' is not declared under points");
        }
        const int index = d.model.PointIndex(point);
        if (d.model.point(index).body != foot_body) {
          reader.Fail(point_key, "point '" + point + "' is on link '" + d.model.point(index).link +
                                     "', not on the foot link '" + foot.link + "'");
        }
        return index;
      };
      foot.toe = point_on_foot(
          key + ".toe", reader.String(reader.Require(entry.second, key, "toe"), key + ".toe"));
      foot.heel = point_on_foot(
          key + ".heel", reader.String(reader.Require(entry.second, key, "heel"), key + ".heel"));
      const std::vector<std::string> contacts = reader.StringList(
          reader.Require(entry.second, key, "contact_points"), key + ".contact_points");
      if (contacts.empty()) reader.Fail(key + ".contact_points", "must name at least one point");
      for (size_t i = 0; i < contacts.size(); ++i) {
        foot.contact_points.push_back(
            point_on_foot(key + ".contact_points[" + std::to_string(i) + "]", contacts[i]));
      }
      d.feet.push_back(foot);
    }
  }
  return d;
}

std::string RobotDescriptionHash(const RobotDescription& robot) {
  std::string parts =
      io::Sha256FileHex(robot.yaml_path.string()) + io::Sha256FileHex(robot.urdf_path.string());
  if (!robot.collision_path.empty()) parts += io::Sha256FileHex(robot.collision_path.string());
  return io::Sha256Hex(parts);
}

}  // namespace ikeer::retarget
