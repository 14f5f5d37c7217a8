// `ikeer robot-check ROBOT_YAML [--map MAP]`: a doctor for a robot description (README "Adding
// a robot"). It loads robot.yaml, its URDF and collision capsules (and a keypoint map) exactly
// as a job does, then prints what a new robot's author needs to see and every problem it finds:
//   - the kinematic chains (root -> each leaf link) and the joint order of q, with limits,
//     velocity and effort limits;
//   - the mass and the centre of mass at the zero pose;
//   - the leg lengths (root -> sole at the zero pose) and, with a map, each chain's length;
//   - the soles: contact points flat and toe ahead of heel at the zero pose, a support polygon;
//   - capsule collisions at the zero pose and at the map's calibration pose;
//   - the calibration pose inside the joint limits;
//   - every keypoint-map name resolved (the map loads), its metric point sets, and the
//     human -> robot scale of each chain for the neutral SMPL-X skeleton.
// Each problem is one line "error: ..." or "warning: ..."; the exit code is 2 when there is an
// error (nothing a job could run with), 0 otherwise.
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/smplx_skeleton.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;
using retarget::RobotModel;

// Thresholds of the checks (what counts as a problem), each with its reason.
constexpr double kFlatSoleM = 1e-3;       // contact points of one sole level within 1 mm
constexpr double kZeroPoseDepthM = 1e-3;  // capsules may touch, not overlap, at the zero pose
constexpr double kScaleLow = 0.3;         // a human->robot scale outside [0.3, 2] is suspect
constexpr double kScaleHigh = 2.0;
constexpr double kSideMismatch = 0.05;  // left and right chains within 5 % of each other

std::string Num(double v, int precision = 4) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}
std::string Vec(const Eigen::Vector3d& v) {
  return "(" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + ")";
}

class Report {
 public:
  void Info(const std::string& line) { std::cout << "  " << line << "\n"; }
  void Section(const std::string& title) { std::cout << title << "\n"; }
  void Warning(const std::string& line) {
    std::cout << "warning: " << line << "\n";
    ++warnings_;
  }
  void Error(const std::string& line) {
    std::cout << "error: " << line << "\n";
    ++errors_;
  }
  int errors() const { return errors_; }
  int warnings() const { return warnings_; }

 private:
  int errors_ = 0, warnings_ = 0;
};

void CheckJoints(const retarget::RobotDescription& robot, Report* r) {
  const RobotModel& model = robot.model;
  r->Section("joints (the order of q):");
  for (int j = 0; j < model.num_q(); ++j) {
    const RobotModel::Joint& joint = model.joint(j);
    const RobotModel::Body& body = model.body(joint.body);
    const Eigen::Vector3d axis = body.axis_J;
    r->Info(std::to_string(j) + " " + joint.name + ": " + model.body(body.parent).link + " -> " +
            body.link + ", axis " + Vec(axis) + ", limits [" + Num(joint.lower) + ", " +
            Num(joint.upper) + "] rad, velocity " + Num(joint.velocity) + " rad/s, effort " +
            Num(joint.effort) + " N m");
    if (!std::isfinite(joint.lower) || !std::isfinite(joint.upper)) {
      r->Warning("joint " + joint.name + " has no position limits (continuous): joint_limits " +
                 "never drops it and the IK bounds leave it free");
    } else if (!(joint.lower < joint.upper)) {
      r->Error("joint " + joint.name + ": lower limit " + Num(joint.lower) +
               " is not below the upper limit " + Num(joint.upper));
    } else if (joint.lower > 0.0 || joint.upper < 0.0) {
      r->Warning("joint " + joint.name + ": the zero pose (0 rad) is outside its limits [" +
                 Num(joint.lower) + ", " + Num(joint.upper) + "]");
    }
    if (!std::isfinite(joint.velocity) || joint.velocity <= 0.0) {
      r->Error("joint " + joint.name + ": no positive velocity limit in the URDF " +
               "(robot_attributes' joint_velocity check and the joint_velocity loss need it)");
    }
    if (!std::isfinite(joint.effort)) {
      r->Warning("joint " + joint.name + ": no effort limit in the URDF");
    }
  }
  // Chains: root -> every leaf body, as the path of joints.
  r->Section("chains (root -> leaf):");
  std::vector<bool> has_child(static_cast<size_t>(model.num_bodies()), false);
  for (int b = 1; b < model.num_bodies(); ++b) has_child[model.body(b).parent] = true;
  for (int b = 1; b < model.num_bodies(); ++b) {
    if (has_child[static_cast<size_t>(b)]) continue;
    std::vector<std::string> joints;
    for (int c = b; c > 0; c = model.body(c).parent) {
      joints.insert(joints.begin(), std::to_string(model.body(c).q_index));
    }
    std::string path;
    for (const std::string& q : joints) path += (path.empty() ? "" : " ") + q;
    r->Info(model.root_link() + " -> " + model.body(b).link + ": q " + path);
  }
}

// FK at `q` with the root at the origin, R_WR = I.
retarget::RobotData<double> Fk(const RobotModel& model, const Eigen::VectorXd& q) {
  retarget::RobotData<double> data(model);
  retarget::ForwardKinematics(model, Eigen::Vector3d::Zero().eval(),
                              Eigen::Matrix3d::Identity().eval(), q, &data);
  return data;
}

void CheckMassAndFeet(const retarget::RobotDescription& robot, Report* r) {
  const RobotModel& model = robot.model;
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model.num_q());
  const retarget::RobotData<double> data = Fk(model, q0);
  r->Section("mass and centre of mass (zero pose, root at the origin):");
  r->Info("mass " + Num(model.total_mass()) + " kg, CoM " +
          Vec(retarget::CenterOfMass(model, data)) + " m");
  if (!(model.total_mass() > 0.0)) r->Error("the URDF's total mass is " + Num(model.total_mass()));
  for (int b = 0; b < model.num_bodies(); ++b) {
    if (model.body(b).mass <= 0.0) {
      r->Warning("body " + model.body(b).link + " has no mass (the balance check ignores it)");
    }
  }

  r->Section("feet and soles (zero pose):");
  if (robot.feet.size() != 2) {
    r->Error("robot.yaml declares " + std::to_string(robot.feet.size()) +
             " feet; the contact and balance checks expect two (left, right)");
  }
  double lowest = 0.0;
  for (const retarget::FootDescription& foot : robot.feet) {
    const Eigen::Vector3d toe = data.p_WP[foot.toe], heel = data.p_WP[foot.heel];
    double lo = toe.z(), hi = toe.z();
    for (int c : foot.contact_points) {
      lo = std::min(lo, data.p_WP[c].z());
      hi = std::max(hi, data.p_WP[c].z());
    }
    lo = std::min(lo, heel.z());
    hi = std::max(hi, heel.z());
    lowest = std::min(lowest, lo);
    r->Info(foot.name + " (" + foot.link + "): toe " + Vec(toe) + ", heel " + Vec(heel) + ", " +
            std::to_string(foot.contact_points.size()) + " contact points; leg length (root " +
            "origin -> sole) " + Num(-lo) + " m");
    if (hi - lo > kFlatSoleM) {
      r->Warning("foot " + foot.name + ": its toe, heel and contact points are not level at the " +
                 "zero pose (" + Num((hi - lo) * 1000.0, 3) + " mm apart): is the sole flat?");
    }
    if (!(toe.x() > heel.x())) r->Error("foot " + foot.name + ": the toe is not ahead of the heel");
    if (foot.contact_points.size() < 3) {
      r->Error("foot " + foot.name + ": fewer than 3 contact points make no support polygon");
    }
    if (foot.name != "left" && foot.name != "right") {
      r->Warning("foot '" + foot.name + "': contacts are matched by the names left / right");
    }
  }
  if (lowest > -0.2) r->Error("the soles are " + Num(-lowest) + " m below the root at zero pose");
}

void CheckCollisions(const retarget::RobotDescription& robot, const Eigen::VectorXd& q,
                     const std::string& pose, bool error, Report* r) {
  if (robot.collision_path.empty()) return;
  const retarget::CollisionModel collision =
      retarget::CollisionModel::Load(robot.collision_path, robot.model);
  const retarget::RobotData<double> data = Fk(robot.model, q);
  const std::vector<double> d = collision.PairDistances(data);
  int overlapping = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (-d[i] <= kZeroPoseDepthM) continue;
    ++overlapping;
    const auto& [a, b] = collision.pairs()[i];
    const std::string line = pose + " pose: capsules of " + collision.capsule(a).link + " and " +
                             collision.capsule(b).link + " overlap by " + Num(-d[i] * 1000, 3) +
                             " mm (" + collision.path().string() +
                             "; list the pair in ignore_pairs if they are neighbours)";
    if (error) {
      r->Error(line);
    } else {
      r->Warning(line);
    }
  }
  if (overlapping == 0) {
    const retarget::SelfContact c = collision.Deepest(data);
    r->Info(pose + " pose: no capsule overlap (" + std::to_string(collision.num_capsules()) +
            " capsules, " + std::to_string(collision.pairs().size()) + " pairs" +
            (c.capsule_a >= 0 ? ", closest " + collision.capsule(c.capsule_a).link + " / " +
                                    collision.capsule(c.capsule_b).link + " " +
                                    Num(-c.depth_m * 1000, 3) + " mm apart"
                              : "") +
            ")");
  }
}

void CheckMap(const retarget::RobotDescription& robot, const fs::path& map_path, Report* r) {
  r->Section("keypoint map " + map_path.string() + ":");
  std::unique_ptr<retarget::KeypointMap> map;
  try {
    map = std::make_unique<retarget::KeypointMap>(retarget::KeypointMap::Load(map_path, robot));
  } catch (const Error& e) {
    r->Error(e.what());
    return;
  }
  const RobotModel& model = robot.model;
  r->Info(std::to_string(map->num_keypoints()) + " keypoints, every name resolved:");
  for (const retarget::Keypoint& kp : map->keypoints()) {
    r->Info("  " + kp.name + " <- SMPL-X " + std::string(retarget::SmplxJointName(kp.human_joint)) +
            ": " + kp.robot + " (rotation " + kp.robot_rotation + ")" +
            (kp.foot >= 0 ? ", on foot " + robot.feet[static_cast<size_t>(kp.foot)].name : ""));
  }
  const retarget::MetricPointSets& sets = map->metrics();
  const auto names = [&](const std::vector<int>& ks) {
    std::string s;
    for (int k : ks) s += (s.empty() ? "" : ", ") + map->keypoint(k).name;
    return s;
  };
  r->Info("metrics: g_mpjpe [" + names(sets.g_mpjpe) + "], jerk [" + names(sets.jerk) +
          "], energy [" + names(sets.energy) + "], align " + std::to_string(sets.align.size()) +
          " points");

  // Calibration pose: inside the limits, and (as the zero pose) free of capsule overlaps.
  const Eigen::VectorXd& qc = map->calibration_q();
  for (int j = 0; j < model.num_q(); ++j) {
    const RobotModel::Joint& joint = model.joint(j);
    if (qc(j) < joint.lower || qc(j) > joint.upper) {
      r->Error("calibration_pose: " + joint.name + " = " + Num(qc(j)) + " rad is outside its " +
               "limits [" + Num(joint.lower) + ", " + Num(joint.upper) + "] (" + map_path.string() +
               ")");
    }
  }
  CheckCollisions(robot, qc, "calibration", false, r);

  // Scale per chain for the neutral SMPL-X skeleton.
  r->Section("human -> robot scale (neutral SMPL-X skeleton):");
  try {
    const retarget::HumanScaling s = ComputeHumanScaling(*map, retarget::SmplxSkeleton::Neutral());
    for (const retarget::ChainScale& c : s.chains) {
      r->Info(c.name + ": robot " + Num(c.robot_length) + " m / human " + Num(c.human_length) +
              " m = " + Num(c.scale) + (c.from_config ? " (set in the map)" : ""));
      if (c.scale < kScaleLow || c.scale > kScaleHigh) {
        r->Warning("chain " + c.name + ": scale " + Num(c.scale) + " is outside [" +
                   Num(kScaleLow) + ", " + Num(kScaleHigh) + "]: check its keypoints and the " +
                   "calibration pose");
      }
    }
    r->Info("root: " + Num(s.root_scale) + (s.root_from_config ? " (set in the map)" : ""));
    for (const retarget::ChainScale& c : s.chains) {
      if (c.name.rfind("left_", 0) != 0) continue;
      const std::string other = "right_" + c.name.substr(5);
      for (const retarget::ChainScale& o : s.chains) {
        if (o.name == other && std::abs(c.scale - o.scale) > kSideMismatch * c.scale) {
          r->Warning("chains " + c.name + " and " + other + " differ by more than 5 % (" +
                     Num(c.scale) + " vs " + Num(o.scale) + ")");
        }
      }
    }
  } catch (const Error& e) {
    r->Error(e.what());
  }
}

cli::Action Setup(CLI::App* sub) {
  auto robot_yaml = std::make_shared<std::string>();
  auto map = std::make_shared<std::string>();
  sub->add_option("robot_yaml", *robot_yaml, "the robot description (robot.yaml)")->required();
  sub->add_option("--map", *map, "a keypoint map to check against the robot");
  return [robot_yaml, map]() -> int {
    Report r;
    std::cout << "robot-check " << *robot_yaml << "\n";
    std::unique_ptr<retarget::RobotDescription> robot;
    try {
      robot =
          std::make_unique<retarget::RobotDescription>(retarget::LoadRobotDescription(*robot_yaml));
    } catch (const Error& e) {
      r.Error(e.what());
      std::cout << "1 error\n";
      return cli::kExitConfigError;
    }
    try {
      r.Info("robot " + robot->name + ": " + std::to_string(robot->model.num_q()) + " joints, " +
             std::to_string(robot->model.num_bodies()) + " bodies, root " + robot->root_link +
             ", URDF " + robot->urdf_path.string() + ", description hash " +
             retarget::RobotDescriptionHash(*robot).substr(0, 12));
      CheckJoints(*robot, &r);
      CheckMassAndFeet(*robot, &r);
      r.Section("capsules:");
      if (robot->collision_path.empty()) {
        r.Warning("robot.yaml has no `collision` file: robot_attributes cannot run");
      } else {
        CheckCollisions(*robot, Eigen::VectorXd::Zero(robot->model.num_q()), "zero", true, &r);
      }
      if (!map->empty()) CheckMap(*robot, *map, &r);
    } catch (const Error& e) {
      r.Error(e.what());
    }
    std::cout << r.errors() << " error(s), " << r.warnings() << " warning(s)\n";
    return r.errors() > 0 ? cli::kExitConfigError : cli::kExitOk;
  };
}

}  // namespace

IKEER_COMMAND("robot-check",
              "Check a robot description (and a keypoint map) before running a job on it", Setup);
