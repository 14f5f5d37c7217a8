#include "retarget/metrics/metric_point_sets.h"

#include <algorithm>

#include "io/error.h"
#include "retarget/keypoint_map.h"
#include "retarget/robot_description.h"
#include "retarget/yaml_file_reader.h"

namespace ikeer::retarget {

MetricPointSets ParseMetricPointSets(const YAML::Node& node, const KeypointMap& map,
                                     const RobotDescription& robot) {
  const YamlFileReader reader(map.path(), "keypoint map");
  if (!node)
    reader.Fail("metrics",
                "missing (the point sets of the metrics; see "
                "retarget/metrics/metric_point_sets.h)");
  reader.CheckKeys(node, "metrics", {"g_mpjpe", "jerk", "energy", "align"});
  const auto keypoint = [&](const YAML::Node& n, const std::string& key) {
    const std::string name = reader.String(n, key);
    for (int k = 0; k < map.num_keypoints(); ++k) {
      if (map.keypoint(k).name == name) return k;
    }
    reader.Fail(key, "'" + name + "' is not a keypoint of the map");
  };
  const auto list = [&](const std::string& name) {
    const std::string key = "metrics." + name;
    const YAML::Node l = reader.Require(node, "metrics", name);
    if (!l.IsSequence() || l.size() == 0) reader.Fail(key, "must be a non-empty list");
    std::vector<int> out;
    for (size_t i = 0; i < l.size(); ++i) {
      const std::string item = key + "[" + std::to_string(i) + "]";
      const int k = l[i].IsMap()
                        ? keypoint(reader.Require(l[i], item, "keypoint"), item + ".keypoint")
                        : keypoint(l[i], item);
      if (std::find(out.begin(), out.end(), k) != out.end()) {
        reader.Fail(item, "'" + map.keypoint(k).name + "' is listed twice");
      }
      out.push_back(k);
    }
    return out;
  };
  MetricPointSets sets;
  sets.g_mpjpe = list("g_mpjpe");
  sets.jerk = list("jerk");
  sets.energy = list("energy");
  const std::vector<int> align = list("align");
  const RobotModel& model = robot.model;
  for (size_t i = 0; i < align.size(); ++i) {
    const std::string key = "metrics.align[" + std::to_string(i) + "]";
    const YAML::Node e = node["align"][i];
    if (!e.IsMap()) {
      reader.Fail(key, "must be {keypoint: <name>, link: <link or point>, scale: root | <chain>}");
    }
    reader.CheckKeys(e, key, {"keypoint", "link", "scale"});
    AlignPoint a;
    a.keypoint = align[i];
    a.human_joint = map.keypoint(a.keypoint).human_joint;
    a.link = reader.String(reader.Require(e, key, "link"), key + ".link");
    if (model.HasPoint(a.link)) {
      const RobotModel::Point& point = model.point(model.PointIndex(a.link));
      a.body = point.body;
      a.p_BP = point.p_BP;
    } else if (model.HasFrame(a.link)) {
      const RobotModel::Frame& frame = model.frame(model.FrameIndex(a.link));
      a.body = frame.body;
      a.p_BP = frame.X_BF.p;
    } else {
      reader.Fail(key + ".link", "'" + a.link + "' is neither a link of robot '" + robot.name +
                                     "' (" + robot.urdf_path.string() +
                                     ") nor a point declared in " + robot.yaml_path.string());
    }
    const std::string scale = reader.String(reader.Require(e, key, "scale"), key + ".scale");
    if (scale != "root") {
      const auto& chains = map.chains();
      if (std::none_of(chains.begin(), chains.end(),
                       [&](const KeypointChain& c) { return c.name == scale; })) {
        reader.Fail(key + ".scale", "'" + scale + "' is not a chain of the map (or `root`)");
      }
      a.chain = scale;
    }
    sets.align.push_back(std::move(a));
  }
  return sets;
}

}  // namespace ikeer::retarget
