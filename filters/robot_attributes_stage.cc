#include "filters/robot_attributes_stage.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "curation/core/frame_ranges.h"
#include "curation/core/products.h"
#include "filters/balance.h"
#include "filters/reachability_map.h"
#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/ground_contact.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/metrics/motion_metrics.h"
#include "retarget/retarget_setup.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::filters {
namespace {

using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;
using retarget::CollisionModel;
using retarget::SelfContact;

constexpr char kStageName[] = "robot_attributes";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Num(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// Runs of true of at least `min_length` frames.
std::vector<curation::FrameRange> LongRuns(const std::vector<bool>& mask, int min_length) {
  std::vector<curation::FrameRange> out;
  for (const curation::FrameRange& r : curation::RangesOf(mask)) {
    if (r.size() >= min_length) out.push_back(r);
  }
  return out;
}

class RobotAttributesStage : public curation::Stage {
 public:
  RobotAttributesStage(const Params& p, const curation::JobResources& r)
      : robot_(r.robot.get()),
        joint_limit_tolerance_(p.GetDouble("joint_limit_tolerance_rad")),
        velocity_limit_scale_(p.GetDouble("velocity_limit_scale")),
        max_velocity_fraction_(p.GetDouble("max_velocity_frame_fraction")),
        collision_depth_(p.GetDouble("self_collision_depth_m")),
        collision_max_frames_(p.GetInt("self_collision_max_frames")),
        max_unreachable_(p.GetDouble("max_unreachable_fraction")),
        max_g_mpjpe_(p.GetDouble("max_g_mpjpe_m")),
        max_skating_(p.GetDouble("max_skating_mps")),
        skating_height_(p.GetDouble("skating_height_m")),
        contact_height_(p.GetDouble("contact_height_m")),
        balance_margin_(p.GetDouble("balance_margin_m")),
        balance_min_s_(p.GetDouble("balance_min_s")),
        balance_zmp_(p.GetString("balance_model") == "zmp") {
    if (robot_ == nullptr) throw Error(std::string(kStageName) + ": the job has no robot");
    if (robot_->collision_path.empty()) {
      throw Error(std::string(kStageName) + ": robot description " + robot_->yaml_path.string() +
                  " has no `collision` file (self-collision capsules)");
    }
    collision_ = std::make_unique<CollisionModel>(
        CollisionModel::Load(robot_->collision_path, robot_->model));
    if (r.retarget == nullptr) {
      throw Error(std::string(kStageName) + ": the job has no retarget set-up");
    }
    setup_ = r.retarget;
    map_ = &setup_->map;
    mpjpe_keypoints_ = setup_->metrics().g_mpjpe;
    for (const retarget::FootDescription& foot : robot_->feet) {
      foot_points_.push_back(foot.toe);
      foot_points_.push_back(foot.heel);
    }

    // Reachability: one map per reach keypoint, built for the point that keypoint tracks (a
    // named point or a link origin, as the keypoint map names it).
    reach_keypoints_ = map_->ResolveKeypoints(p.GetStringList("reach_keypoints"));
    std::vector<std::string> effectors;
    for (const int k : reach_keypoints_) {
      reach_names_.push_back(map_->keypoint(k).name);
      effectors.push_back(map_->keypoint(k).robot);
    }
    if (!effectors.empty()) {
      ReachabilityOptions o;
      o.samples = p.GetInt("reach_samples");
      o.resolution_m = p.GetDouble("reach_resolution_m");
      o.tolerance_m = p.GetDouble("reach_tolerance_m");
      o.seed = static_cast<uint64_t>(p.GetInt("reach_seed"));
      reach_ = ReachabilityMaps::LoadOrBuild(*robot_, r.robot_hash, effectors, o, r.cache_dir);
    }
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.retarget) {
      return StageResult::Fail("no_targets", "robot_attributes needs the retarget inputs");
    }
    if (seq.robot.empty()) {
      return StageResult::Fail("no_robot", "robot_attributes needs a retargeting stage first");
    }
    const retarget::RobotTrajectory& traj = seq.robot;
    const retarget::RobotModel& model = robot_->model;
    const int T = traj.frames();
    const int N = model.num_q();
    const double fps = traj.fps;
    if (traj.q.cols() != N || traj.p_WR.rows() != T || static_cast<int>(traj.R_WR.size()) != T) {
      return StageResult::Fail("bad_trajectory",
                               "the robot trajectory's q is " + std::to_string(T) + " x " +
                                   std::to_string(traj.q.cols()) + " (model: " + std::to_string(N) +
                                   " joints), p_WR has " + std::to_string(traj.p_WR.rows()) +
                                   " rows, R_WR " + std::to_string(traj.R_WR.size()));
    }

    // The targets the trajectory was solved for (a trimmed piece's are the whole sequence's).
    const retarget::RetargetTargets& targets = seq.retarget->targets;
    if (targets.frames() != T) {
      return StageResult::Fail("frame_mismatch", "the human has " +
                                                     std::to_string(targets.frames()) +
                                                     " frames, the robot " + std::to_string(T));
    }

    Metrics m;
    const Eigen::VectorXd lower = model.lower_limits(), upper = model.upper_limits();
    const Eigen::VectorXd vmax = model.velocity_limits() * velocity_limit_scale_;

    // --- joint limits (JointLimitViolation for the summary, per frame for the bad frames) ---
    const retarget::JointViolation violation = retarget::JointLimitViolation(traj.q, lower, upper);
    m["joint_violation_max_rad"] = violation.max_rad;
    m["joint_violation_frames"] = violation.frame_fraction;
    std::vector<bool> limit_bad(static_cast<size_t>(T), false);
    // A float rounding at a limit (5.6e-17 rad) is never a violation, even at tolerance 0.
    const double limit_tolerance =
        std::max(joint_limit_tolerance_, retarget::kJointViolationTolerance);
    double limit_worst = 0.0;
    int limit_frame = -1, limit_joint = -1;
    for (int t = 0; t < T; ++t) {
      for (int j = 0; j < N; ++j) {
        const double v = std::max({0.0, lower(j) - traj.q(t, j), traj.q(t, j) - upper(j)});
        if (v > limit_tolerance) limit_bad[t] = true;
        if (v > limit_worst) limit_worst = v, limit_frame = t, limit_joint = j;
      }
    }

    // --- joint velocity: backward differences, frame t holds the step from t − 1 ---
    std::vector<bool> velocity_bad(static_cast<size_t>(T), false);
    double max_ratio = 0.0, max_speed = 0.0;
    int ratio_joint = -1, ratio_frame = -1, over_frames = 0;
    for (int t = 1; t < T; ++t) {
      for (int j = 0; j < N; ++j) {
        const double speed = std::abs(traj.q(t, j) - traj.q(t - 1, j)) * fps;
        max_speed = std::max(max_speed, speed);
        const double ratio = std::isfinite(vmax(j)) && vmax(j) > 0 ? speed / vmax(j) : 0.0;
        if (ratio > max_ratio) max_ratio = ratio, ratio_joint = j, ratio_frame = t;
        if (ratio > 1.0) velocity_bad[t] = true;
      }
      over_frames += velocity_bad[t] ? 1 : 0;
    }
    const double over_frac = T > 1 ? static_cast<double>(over_frames) / (T - 1) : 0.0;
    m["joint_velocity_max_ratio"] = max_ratio;
    m["joint_velocity_max_radps"] = max_speed;
    m["joint_velocity_over_frac"] = over_frac;

    // --- per-frame kinematics: collision, reach, MPJPE points, feet, CoM ---
    std::vector<bool> collision_bad(static_cast<size_t>(T), false);
    double depth_max = -std::numeric_limits<double>::infinity();
    int depth_frame = -1, collision_frames = 0;
    SelfContact deepest;
    const int R = static_cast<int>(reach_keypoints_.size());
    std::vector<bool> unreachable_any(static_cast<size_t>(T), false);
    std::vector<int> unreachable_count(static_cast<size_t>(R), 0);
    std::vector<int> unreachable_first(static_cast<size_t>(R), -1);
    std::vector<Eigen::Vector3d> p_robot, p_target;
    p_robot.reserve(static_cast<size_t>(T) * mpjpe_keypoints_.size());
    p_target.reserve(p_robot.capacity());
    Eigen::MatrixXd feet(T, 3 * static_cast<Eigen::Index>(foot_points_.size()));
    // Balance (filters/balance.h): support feet from the contact labels and the floor.
    const BalanceTrace balance = MeasureBalance(*robot_, traj, contact_height_);

    retarget::RobotData<double> data(model);
    for (int t = 0; t < T; ++t) {
      const Eigen::Matrix3d R_WR = traj.R_WR[t].normalized().toRotationMatrix();
      const Eigen::Vector3d p_WR = traj.p_WR.row(t).transpose();
      const Eigen::VectorXd q = traj.q.row(t).transpose();
      retarget::ForwardKinematics(model, p_WR, R_WR, q, &data);

      const SelfContact c = collision_->Deepest(data);
      if (c.depth_m > collision_depth_) {
        collision_bad[t] = true;
        ++collision_frames;
      }
      if (c.depth_m > depth_max) depth_max = c.depth_m, depth_frame = t, deepest = c;

      for (int e = 0; e < R; ++e) {
        const Eigen::Vector3d p_RE =
            R_WR.transpose() * (targets.position(t, reach_keypoints_[e]) - p_WR);
        if (!reach_->Reachable(e, p_RE)) {
          unreachable_any[t] = true;
          if (unreachable_count[e]++ == 0) unreachable_first[e] = t;
        }
      }

      for (int k : mpjpe_keypoints_) {
        const retarget::Keypoint& kp = map_->keypoint(k);
        p_robot.push_back(data.X_WB[kp.body] * kp.p_BP);
        p_target.push_back(targets.position(t, k));
      }
      for (size_t i = 0; i < foot_points_.size(); ++i) {
        feet.block<1, 3>(t, 3 * static_cast<Eigen::Index>(i)) =
            data.p_WP[foot_points_[i]].transpose();
      }
    }
    m["self_collision_depth_max_m"] = T > 0 && collision_->num_capsules() > 0 ? depth_max : kNaN;
    m["self_collision_frames"] = collision_frames;

    const int unreachable_frames =
        static_cast<int>(std::count(unreachable_any.begin(), unreachable_any.end(), true));
    const double unreachable_frac = T > 0 ? static_cast<double>(unreachable_frames) / T : 0.0;
    m["unreachable_frac"] = unreachable_frac;
    for (int e = 0; e < R; ++e) {
      m["unreachable_frac_" + reach_names_[e]] =
          T > 0 ? static_cast<double>(unreachable_count[e]) / T : 0.0;
    }

    const double g_mpjpe = retarget::GlobalMpjpe(p_robot, p_target);
    m["g_mpjpe_m"] = g_mpjpe;
    const double skating = retarget::SkatingVelocity(feet, fps, 0.0, skating_height_);
    m["skating_mps"] = skating;

    const std::vector<double>& outside = balance_zmp_ ? balance.zmp_outside : balance.com_outside;
    const double com_max = balance.com_outside_max(), zmp_max = balance.zmp_outside_max();
    std::vector<bool> off_balance(static_cast<size_t>(T), false);
    for (int t = 0; t < T; ++t) off_balance[t] = outside[t] > balance_margin_;  // NaN: false
    int longest = 0;
    for (const curation::FrameRange& run : curation::RangesOf(off_balance)) {
      longest = std::max(longest, run.size());
    }
    m["balance_support_frac"] = T > 0 ? static_cast<double>(balance.support_frames) / T : 0.0;
    m["zmp_unloaded_frac"] = T > 0 ? static_cast<double>(balance.unloaded_frames) / T : 0.0;
    m["com_outside_max_m"] = com_max;
    m["zmp_margin_max_m"] = zmp_max;
    m["balance_outside_max_s"] = longest / fps;

    // --- the checks, in order ---
    if (limit_worst > limit_tolerance) {
      return StageResult::Drop(
                 "joint_limits",
                 model.joint(limit_joint).name + " is " + Num(limit_worst, 4) +
                     " rad beyond its URDF limits [" + Num(lower(limit_joint), 4) + ", " +
                     Num(upper(limit_joint), 4) + "] at frame " + std::to_string(limit_frame) +
                     " (> joint_limit_tolerance_rad = " + Num(joint_limit_tolerance_, 4) + ")",
                 m)
          .WithBadFrames(curation::RangesOf(limit_bad));
    }
    if (over_frames > 0 && over_frac > max_velocity_fraction_) {
      return StageResult::Drop(
                 "joint_velocity",
                 model.joint(ratio_joint).name + " moves at " + Num(max_ratio, 2) + " x " +
                     Num(velocity_limit_scale_, 2) + " x its URDF velocity limit (" +
                     Num(model.joint(ratio_joint).velocity, 1) + " rad/s) at frame " +
                     std::to_string(ratio_frame) + "; " + std::to_string(over_frames) +
                     " frames over (fraction " + Num(over_frac, 4) +
                     " > max_velocity_frame_fraction = " + Num(max_velocity_fraction_, 4) + ")",
                 m)
          .WithBadFrames(curation::RangesOf(velocity_bad));
    }
    if (collision_frames > collision_max_frames_) {
      return StageResult::Drop("self_collision",
                               collision_->capsule(deepest.capsule_a).link + " and " +
                                   collision_->capsule(deepest.capsule_b).link +
                                   " interpenetrate by " + Num(depth_max) + " m at frame " +
                                   std::to_string(depth_frame) + "; " +
                                   std::to_string(collision_frames) + " frames deeper than " +
                                   Num(collision_depth_) + " m (> self_collision_max_frames = " +
                                   std::to_string(collision_max_frames_) + ")",
                               m)
          .WithBadFrames(curation::RangesOf(collision_bad));
    }
    if (unreachable_frac > max_unreachable_) {
      int worst = 0;
      for (int e = 1; e < R; ++e) {
        if (unreachable_count[e] > unreachable_count[worst]) worst = e;
      }
      return StageResult::Drop(
                 "unreachable",
                 "the scaled human " + reach_names_[worst] + " target is outside the robot's " +
                     "reach on " + std::to_string(unreachable_count[worst]) + " frames (first " +
                     std::to_string(unreachable_first[worst]) + "); frames with a target out " +
                     "of reach: " + Num(unreachable_frac) +
                     " > max_unreachable_fraction = " + Num(max_unreachable_),
                 m)
          .WithBadFrames(curation::RangesOf(unreachable_any));
    }
    if (g_mpjpe > max_g_mpjpe_) {
      return StageResult::Drop("pose_error",
                               "G_MPJPE " + Num(g_mpjpe) + " m over PHUMA's 12 keypoints (> " +
                                   "max_g_mpjpe_m = " + Num(max_g_mpjpe_) + ")",
                               m);
    }
    if (!std::isnan(skating) && skating > max_skating_) {
      return StageResult::Drop("skating",
                               "the feet slide at " + Num(skating) +
                                   " m/s while on the ground (> " +
                                   "max_skating_mps = " + Num(max_skating_) + ")",
                               m);
    }
    const int min_run = std::max(1, static_cast<int>(std::ceil(balance_min_s_ * fps - 1e-9)));
    const std::vector<curation::FrameRange> unbalanced = LongRuns(off_balance, min_run);
    if (!unbalanced.empty()) {
      return StageResult::Drop(
                 "balance",
                 std::string(balance_zmp_ ? "the zero-moment point" : "the centre of mass") +
                     " is up to " + Num(balance_zmp_ ? zmp_max : com_max) +
                     " m outside the support polygon; beyond balance_margin_m = " +
                     Num(balance_margin_) + " for " + Num(longest / fps, 2) +
                     " s in a row from frame " + std::to_string(unbalanced.front().begin) +
                     " (>= balance_min_s = " + Num(balance_min_s_, 2) + ")",
                 m)
          .WithBadFrames(unbalanced);
    }
    return StageResult::Keep(std::move(m));
  }

 private:
  const retarget::RobotDescription* robot_;
  const double joint_limit_tolerance_;
  const double velocity_limit_scale_, max_velocity_fraction_;
  const double collision_depth_;
  const int64_t collision_max_frames_;
  const double max_unreachable_;
  const double max_g_mpjpe_;
  const double max_skating_, skating_height_;
  const double contact_height_, balance_margin_, balance_min_s_;
  const bool balance_zmp_;  // balance_model: zmp (else static: the CoM projection)
  std::unique_ptr<CollisionModel> collision_;
  std::shared_ptr<const retarget::RetargetSetup> setup_;
  const retarget::KeypointMap* map_ = nullptr;  // setup_->map
  std::shared_ptr<const ReachabilityMaps> reach_;
  std::vector<std::string> reach_names_;
  std::vector<int> reach_keypoints_, mpjpe_keypoints_, foot_points_;
};

}  // namespace

curation::StageInfo RobotAttributesStageInfo() {
  const ReachabilityOptions reach;
  curation::ParamDecls d;
  d.Moved("keypoint_map", "moved to the job's `retarget.keypoint_map`")
      .Double("joint_limit_tolerance_rad", 0.01, 0.0, 3.2,
              "allowed overshoot of the URDF position limits (rad); ProtoMotions and PHUMA count "
              "any violation, this absorbs the refinement's soft-penalty overshoot")
      .Double("velocity_limit_scale", 1.0, 0.01, 100.0,
              "joint speed limit = this x the URDF velocity limit (G1: 20-37 rad/s; "
              "ProtoMotions caps any DoF at 40 rad/s)")
      .Double("max_velocity_frame_fraction", 0.0, 0.0, 1.0,
              "drop when more than this fraction of frames exceed a speed limit (0 = any frame, "
              "as ProtoMotions)")
      .Double("self_collision_depth_m", 0.05, 0.0, 1.0,
              "capsule penetration deeper than this is a self-collision (ProtoMotions 5 cm)")
      .Int("self_collision_max_frames", 0, 0, 1000000,
           "drop when more frames than this self-collide (ProtoMotions: any)")
      .StringList("reach_keypoints", {"human_wrists"},
                  "keypoints (of the keypoint map) whose scaled human targets must be in reach; "
                  "human_wrists = those tracking the human wrists; [] = no reach check")
      .Double("max_unreachable_fraction", 0.1, 0.0, 1.0,
              "drop when more than this fraction of frames has a reach target outside the "
              "reachability map (IK-EER Fig. 2 idea; no peer threshold)")
      .Int("reach_samples", reach.samples, 1, 100000000,
           "joint-space samples per reachability map (filters/reachability_map.h)")
      .Double("reach_resolution_m", reach.resolution_m, 0.001, 1.0,
              "reachability octree leaf size (m)")
      .Double("reach_tolerance_m", reach.tolerance_m, 0.0, 1.0,
              "a target this close to a reachable leaf's centre is in reach (m)")
      .Int("reach_seed", static_cast<int64_t>(reach.seed), 0, std::numeric_limits<int64_t>::max(),
           "seed of the reachability sampling")
      .Double("max_g_mpjpe_m", 0.15, 0.0, 10.0,
              "drop when G_MPJPE (PHUMA's 12 keypoints) exceeds this (m); the IK-EER paper's "
              "corpus means are 0.04-0.05 for working retargeters, 0.7-0.9 for failing ones")
      .Double("max_skating_mps", 0.2, 0.0, 100.0,
              "drop when the skating velocity exceeds this (m/s); the IK-EER paper reports "
              "0.063 (IK-EER) to 0.19 (GMR) corpus means")
      .Double("skating_height_m", retarget::kSkatingHeightThreshold, 1e-5, 0.1,
              "a foot point is on the ground below this height for skating (PHUMA: 2.5 mm)")
      .Double("contact_height_m", retarget::kSkatingHeightThreshold, 1e-5, 0.5,
              "balance: besides the feet the retargeting put in contact, a foot bears weight "
              "when its lowest sole contact point is below this height (m; PHUMA's robot-foot "
              "contact band, 2.5 mm)")
      .String("balance_model", "zmp",
              "zmp: the zero-moment point of the whole-body dynamics (CoM acceleration, "
              "centroidal angular momentum rate) must stay in the support polygon of the feet "
              "in contact (labelled or on the floor); static: the CoM ground projection must",
              {"zmp", "static"})
      .Double("balance_margin_m", 0.1, 0.0, 10.0,
              "the ZMP (static: the CoM projection) farther than this outside the support "
              "polygon is off balance (KungfuBot: CoM-CoP distance 0.1 m)")
      .Double("balance_min_s", 2.0, 0.0, 3600.0,
              "drop when off balance this long in a row (KungfuBot: 100 frames at 50 fps)");
  curation::StageInfo info{kStageName,
                           "drop retargeted motion the robot cannot execute (limits, speed, "
                           "self-collision, reach, pose error, skating, balance)",
                           std::move(d),
                           [](const Params& p, const curation::JobResources& r) {
                             return std::make_unique<RobotAttributesStage>(p, r);
                           },
                           {"ik_init"}};
  info.needs_products = {curation::kProductRetarget, curation::kProductTrajectory};
  return info;
}

}  // namespace ikeer::filters
