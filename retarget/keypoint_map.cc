#include "retarget/keypoint_map.h"

#include <algorithm>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "io/error.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_kinematics.h"
#include "retarget/smplx_skeleton.h"
#include "retarget/yaml_file_reader.h"

namespace ikeer::retarget {
namespace {

// Every failure reads "keypoint map <file>: <key>: <problem>".
class MapReader : public YamlFileReader {
 public:
  explicit MapReader(std::filesystem::path path)
      : YamlFileReader(std::move(path), "keypoint map") {}

  double Weight(const YAML::Node& node, const std::string& key) const {
    const double w = Number(node, key);
    if (w < 0.0) Fail(key, "must be >= 0");
    return w;
  }

  // `auto` -> empty; a positive number -> that scale.
  std::optional<double> Scale(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar() && node.as<std::string>() == "auto") return std::nullopt;
    const double s = Number(node, key);
    if (s <= 0.0) Fail(key, "must be `auto` or a positive number");
    return s;
  }
};

// Lowest contact point of `foot` at the calibration pose (the sole plane, foot flat).
double SoleHeight(const RobotData<double>& data, const FootDescription& foot) {
  double z = data.p_WP[foot.contact_points.front()].z();
  for (int p : foot.contact_points) z = std::min(z, data.p_WP[p].z());
  return z;
}

}  // namespace

KeypointMap KeypointMap::Load(const std::filesystem::path& yaml_path,
                              const RobotDescription& robot) {
  const MapReader reader(yaml_path);
  const YAML::Node root = reader.Load();
  if (!root.IsMap()) reader.Fail("(top level)", "must be a mapping");
  reader.CheckKeys(
      root, "",
      {"robot", "stages", "calibration_pose", "root_scale", "chains", "keypoints", "metrics"});
  const RobotModel& model = robot.model;
  const std::string urdf = robot.urdf_path.string();

  KeypointMap map;
  map.path_ = yaml_path;
  map.robot_name_ = reader.String(reader.Require(root, "", "robot"), "robot");
  if (map.robot_name_ != robot.name) {
    reader.Fail("robot", "the map is for robot '" + map.robot_name_ + "', the job's robot is '" +
                             robot.name + "' (" + robot.yaml_path.string() + ")");
  }

  map.stages_ = reader.StringList(reader.Require(root, "", "stages"), "stages");
  if (map.stages_.empty()) reader.Fail("stages", "must name at least one stage");
  for (size_t i = 0; i < map.stages_.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (map.stages_[i] == map.stages_[j]) {
        reader.Fail("stages[" + std::to_string(i) + "]", "'" + map.stages_[i] + "' is repeated");
      }
    }
  }

  // Calibration pose, by joint name; unlisted joints are 0.
  map.calibration_q_ = Eigen::VectorXd::Zero(model.num_q());
  if (const YAML::Node pose = root["calibration_pose"]) {
    if (!pose.IsMap()) reader.Fail("calibration_pose", "must be a mapping of joint -> angle");
    for (const auto& entry : pose) {
      const std::string joint = reader.Key(entry.first, "calibration_pose");
      const std::string key = "calibration_pose." + joint;
      if (!model.HasJoint(joint)) {
        reader.Fail(key, "joint '" + joint + "' is not a movable joint of robot '" + robot.name +
                             "' (" + urdf + ")");
      }
      map.calibration_q_(model.JointIndex(joint)) = reader.Number(entry.second, key);
    }
  }

  if (const YAML::Node s = root["root_scale"]) {
    map.root_scale_ = reader.Scale(s, "root_scale");
  }

  std::map<std::string, int> chain_ids;
  if (const YAML::Node chains = root["chains"]) {
    if (!chains.IsMap()) reader.Fail("chains", "must be a mapping of chain -> auto | scale");
    for (const auto& entry : chains) {
      KeypointChain c;
      c.name = reader.Key(entry.first, "chains");
      if (c.name == "rigid") reader.Fail("chains.rigid", "`rigid` is reserved (not a chain)");
      c.scale = reader.Scale(entry.second, "chains." + c.name);
      chain_ids[c.name] = static_cast<int>(map.chains_.size());
      map.chains_.push_back(c);
    }
  }

  // FK at the calibration pose: root at the origin, R_WR = I.
  RobotData<double> data(model);
  ForwardKinematics(model, Eigen::Vector3d::Zero().eval(), Eigen::Matrix3d::Identity().eval(),
                    map.calibration_q_, &data);
  // R_JR = R_WJ(rest)ᵀ R_WR(calib) with both identity; kept explicit for the convention.
  map.R_JR_ = Eigen::Matrix3d::Identity();

  const YAML::Node keypoints = reader.Require(root, "", "keypoints");
  if (!keypoints.IsMap() || keypoints.size() == 0) {
    reader.Fail("keypoints", "must be a non-empty mapping of keypoint name -> {human, robot, ...}");
  }
  std::map<std::string, int> keypoint_ids;
  std::vector<bool> chain_used(map.chains_.size(), false);
  for (const auto& entry : keypoints) {
    Keypoint kp;
    kp.name = reader.Key(entry.first, "keypoints");
    const std::string key = "keypoints." + kp.name;
    if (keypoint_ids.count(kp.name) != 0) reader.Fail(key, "declared twice");
    const YAML::Node node = entry.second;
    reader.CheckKeys(node, key, {"human", "robot", "robot_rotation", "parent", "chain", "weights"});

    // Human side.
    const std::string human = reader.String(reader.Require(node, key, "human"), key + ".human");
    try {
      kp.human_joint = SmplxJointIndex(human);
    } catch (const Error&) {
      reader.Fail(key + ".human", "'" + human + "' is not an SMPL-X joint name");
    }

    // Robot side: a named point or a link's origin.
    kp.robot = reader.String(reader.Require(node, key, "robot"), key + ".robot");
    std::string position_link;
    if (model.HasPoint(kp.robot)) {
      const RobotModel::Point& point = model.point(model.PointIndex(kp.robot));
      kp.body = point.body;
      kp.p_BP = point.p_BP;
      position_link = point.link;
    } else if (model.HasFrame(kp.robot)) {
      const RobotModel::Frame& frame = model.frame(model.FrameIndex(kp.robot));
      kp.body = frame.body;
      kp.p_BP = frame.X_BF.p;
      position_link = kp.robot;
    } else {
      reader.Fail(key + ".robot", "'" + kp.robot + "' is neither a link of robot '" + robot.name +
                                      "' (" + urdf + ") nor a point declared in " +
                                      robot.yaml_path.string());
    }
    kp.robot_rotation = position_link;
    if (const YAML::Node r = node["robot_rotation"]) {
      kp.robot_rotation = reader.String(r, key + ".robot_rotation");
      if (!model.HasFrame(kp.robot_rotation)) {
        reader.Fail(key + ".robot_rotation", "link '" + kp.robot_rotation + "' is not in robot '" +
                                                 robot.name + "' (" + urdf + ")");
      }
    }
    kp.rotation_frame = model.FrameIndex(kp.robot_rotation);

    // Parent and offset.
    const YAML::Node parent = node["parent"];
    const YAML::Node chain = node["chain"];
    if (!parent) {
      if (!map.keypoints_.empty()) {
        reader.Fail(key + ".parent", "missing (only the first keypoint, the root, has none)");
      }
      if (chain) reader.Fail(key + ".chain", "the root keypoint has no chain");
      kp.offset = Keypoint::Offset::kRoot;
    } else {
      if (map.keypoints_.empty()) {
        reader.Fail(key + ".parent", "the first keypoint is the root and has no parent");
      }
      const std::string parent_name = reader.String(parent, key + ".parent");
      const auto it = keypoint_ids.find(parent_name);
      if (it == keypoint_ids.end()) {
        reader.Fail(key + ".parent",
                    "keypoint '" + parent_name + "' is not declared before '" + kp.name + "'");
      }
      kp.parent = it->second;
      const std::string chain_name =
          reader.String(reader.Require(node, key, "chain"), key + ".chain");
      if (chain_name == "rigid") {
        kp.offset = Keypoint::Offset::kRigid;
      } else {
        const auto c = chain_ids.find(chain_name);
        if (c == chain_ids.end()) {
          reader.Fail(key + ".chain",
                      "chain '" + chain_name + "' is not declared under chains (or use `rigid`)");
        }
        kp.offset = Keypoint::Offset::kScaled;
        kp.chain = c->second;
        chain_used[static_cast<size_t>(kp.chain)] = true;
      }
    }

    // Weights, one set per declared stage.
    const YAML::Node weights = reader.Require(node, key, "weights");
    const std::set<std::string> stage_set(map.stages_.begin(), map.stages_.end());
    reader.CheckKeys(weights, key + ".weights", stage_set);
    for (const std::string& stage : map.stages_) {
      const std::string wkey = key + ".weights." + stage;
      const YAML::Node w = weights[stage];
      if (!w) reader.Fail(wkey, "missing (every keypoint gives weights for every stage)");
      reader.CheckKeys(w, wkey, {"position", "rotation"});
      KeypointWeights kw;
      kw.position = reader.Weight(reader.Require(w, wkey, "position"), wkey + ".position");
      kw.rotation = reader.Weight(reader.Require(w, wkey, "rotation"), wkey + ".rotation");
      kp.weights.push_back(kw);
    }

    // Derived at the calibration pose.
    const Pose<double> X_WF = FramePose(model, data, kp.rotation_frame);
    kp.R_WF_calib = X_WF.R;
    kp.R_JF = kp.R_WF_calib;  // R_WJ(rest) = I for every SMPL-X joint
    kp.p_WP_calib = TransformPoint(data.X_WB[static_cast<size_t>(kp.body)], kp.p_BP);
    if (kp.parent >= 0) {
      const Keypoint& p = map.keypoints_[static_cast<size_t>(kp.parent)];
      kp.p_FparentP = p.R_WF_calib.transpose() * (kp.p_WP_calib - p.p_WP_calib);
      kp.robot_segment_length = (kp.p_WP_calib - p.p_WP_calib).norm();
      if (kp.offset == Keypoint::Offset::kScaled && kp.human_joint == p.human_joint) {
        reader.Fail(key + ".chain", "a scaled segment needs two different human joints ('" + human +
                                        "' is also the parent's)");
      }
    }
    for (size_t f = 0; f < robot.feet.size(); ++f) {
      if (model.frame(robot.feet[f].frame).body == kp.body) {
        kp.foot = static_cast<int>(f);
        kp.sole_height = kp.p_WP_calib.z() - SoleHeight(data, robot.feet[f]);
        if (robot.feet[f].name == "left") kp.contact_side = 0;
        if (robot.feet[f].name == "right") kp.contact_side = 1;
      }
    }

    keypoint_ids[kp.name] = static_cast<int>(map.keypoints_.size());
    map.keypoints_.push_back(std::move(kp));
  }

  for (size_t c = 0; c < map.chains_.size(); ++c) {
    if (!chain_used[c]) {
      reader.Fail("chains." + map.chains_[c].name, "no keypoint uses this chain");
    }
  }
  for (const Keypoint& kp : map.keypoints_) {
    if (kp.offset != Keypoint::Offset::kScaled) continue;
    KeypointChain& c = map.chains_[static_cast<size_t>(kp.chain)];
    c.robot_length += kp.robot_segment_length;
    if (kp.foot >= 0) c.reaches_foot = true;
  }
  for (const KeypointChain& c : map.chains_) {
    if (c.robot_length <= 0.0) {
      reader.Fail("chains." + c.name,
                  "its robot segments have zero length at the calibration pose");
    }
  }
  const Keypoint& root_kp = map.keypoints_.front();
  if (root_kp.body != 0) {
    reader.Fail("keypoints." + root_kp.name + ".robot",
                "the root keypoint must be on the robot's root link '" + model.root_link() + "'");
  }
  map.metrics_ = ParseMetricPointSets(root["metrics"], map, robot);  // needs the keypoints above
  return map;
}

std::vector<int> KeypointMap::ResolveKeypoints(const std::vector<std::string>& names) const {
  std::vector<int> out;
  for (const std::string& name : names) {
    const bool is_keypoint = std::any_of(keypoints_.begin(), keypoints_.end(),
                                         [&](const Keypoint& k) { return k.name == name; });
    if (name != "human_wrists" || is_keypoint) {
      out.push_back(KeypointIndex(name));
      continue;
    }
    for (int j : {smplx_joint::kLeftWrist, smplx_joint::kRightWrist}) {
      if (const int k = KeypointTracking(j); k >= 0) out.push_back(k);
    }
  }
  return out;
}

int KeypointMap::KeypointIndex(const std::string& name) const {
  for (size_t k = 0; k < keypoints_.size(); ++k) {
    if (keypoints_[k].name == name) return static_cast<int>(k);
  }
  throw Error("keypoint map " + path_.string() + ": no keypoint '" + name + "'");
}

std::vector<KeypointWeights> KeypointMap::Weights(const std::string& stage) const {
  for (size_t s = 0; s < stages_.size(); ++s) {
    if (stages_[s] != stage) continue;
    std::vector<KeypointWeights> out;
    out.reserve(keypoints_.size());
    for (const Keypoint& kp : keypoints_) out.push_back(kp.weights[s]);
    return out;
  }
  std::string list;
  for (const std::string& s : stages_) list += (list.empty() ? "" : ", ") + s;
  throw Error("keypoint map " + path_.string() + ": no weights for stage '" + stage +
              "' (stages: " + list + ")");
}

}  // namespace ikeer::retarget
