// robot_attributes' checks one by one (filters/robot_checks/), each built from its own declared
// parameters and run on a G1 trajectory written here, so every figure and verdict has a
// hand-derived value: a joint pushed 0.05 rad past its URDF limit on three frames, a one-frame
// step at 1.5x a joint's speed limit, the left hand driven into the chest (the pose
// collision_model_test derives), targets shifted rigidly by 0.2 m (G_MPJPE = 0.2 exactly), soles
// sliding on the floor at 0.5 m/s, a wrist target 10 m away on four frames, and a body leaning so
// far over its toes that its CoM leaves the support polygon by (CoM x − toe x).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/g1_fixture.h"
#include "common/stage_harness.h"
#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "curation/core/params.h"
#include "curation/core/stage_registry.h"
#include "filters/robot_checks/balance_check.h"
#include "filters/robot_checks/joint_limit_check.h"
#include "filters/robot_checks/joint_velocity_check.h"
#include "filters/robot_checks/pose_error_check.h"
#include "filters/robot_checks/reach_check.h"
#include "filters/robot_checks/self_collision_check.h"
#include "filters/robot_checks/skating_check.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_setup.h"
#include "retarget/robot_kinematics.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::filters {
namespace {

using curation::FrameRange;
using curation::Metrics;
using curation::ParamDecls;
using curation::Params;

constexpr int kT = 30;
constexpr double kFps = 30.0;

const testing::StageHarness& Harness() {
  static const testing::StageHarness* h = new testing::StageHarness;
  return *h;
}
const retarget::RobotDescription& Robot() { return *Harness().resources().robot; }
const retarget::KeypointMap& Map() { return Harness().resources().retarget->map; }

// One check's declared parameters with `overrides` ("name: yaml value") resolved.
template <typename Check>
Params ParamsOf(const std::string& overrides_yaml = "") {
  ParamDecls d;
  Check::Declare(&d);
  if (overrides_yaml.empty()) return curation::DefaultParams(d);
  curation::Diagnostics diag;
  Params p = curation::ResolveParams(d, YAML::Load(overrides_yaml), "check", &diag);
  diag.ThrowIfAny();
  return p;
}

// A standing G1 for kT frames and targets at its own keypoints (zero pose error).
struct Motion {
  retarget::RobotTrajectory traj;
  retarget::RetargetTargets targets;

  void SetFrame(int t, const testing::Standing& s) {
    traj.p_WR.row(t) = s.p_WR.transpose();
    traj.R_WR[static_cast<size_t>(t)] = Eigen::Quaterniond(s.R_WR);
    traj.q.row(t) = s.q.transpose();
  }
  // Targets where the trajectory puts each keypoint, plus `shift`.
  void TargetsOnTheRobot(const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
    const retarget::TrajectoryFk fk(Robot().model, traj);
    targets = retarget::RetargetTargets(kFps, kT, Map().num_keypoints());
    for (int t = 0; t < kT; ++t) {
      for (int k = 0; k < Map().num_keypoints(); ++k) {
        const retarget::Keypoint& kp = Map().keypoint(k);
        targets.mutable_position(t, k) = fk.frame(t).X_WB[kp.body] * kp.p_BP + shift;
      }
    }
  }
};

Motion Standing(double lean = 0.0) {
  Motion m;
  const int N = Robot().model.num_q();
  m.traj.fps = kFps;
  m.traj.p_WR.resize(kT, 3);
  m.traj.R_WR.resize(kT);
  m.traj.q.resize(kT, N);
  m.traj.contacts = Eigen::MatrixXd::Ones(kT, 2);
  for (int t = 0; t < kT; ++t) m.SetFrame(t, testing::StandingPose(Robot(), lean));
  m.TargetsOnTheRobot();
  return m;
}

// Runs `check` on `m` (its FK made here).
std::optional<CheckDrop> RunCheck(const RobotCheck& check, const Motion& m, Metrics* metrics) {
  const retarget::TrajectoryFk fk(Robot().model, m.traj);
  const RobotCheckInput in{Robot(), m.traj, fk, m.targets};
  return check.Run(in, metrics);
}

void ExpectRanges(const std::vector<FrameRange>& got, const std::vector<FrameRange>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].begin, want[i].begin) << i;
    EXPECT_EQ(got[i].end, want[i].end) << i;
  }
}

std::set<std::string> Names(const ParamDecls& d) {
  std::set<std::string> out;
  for (const curation::ParamSpec& s : d.specs()) out.insert(s.name);
  return out;
}

TEST(RobotChecks, EachCheckDeclaresItsOwnParametersAndTheStageAllOfThem) {
  ParamDecls limit, speed, collision, reach, pose, skating, balance;
  JointLimitCheck::Declare(&limit);
  JointVelocityCheck::Declare(&speed);
  SelfCollisionCheck::Declare(&collision);
  ReachCheck::Declare(&reach);
  PoseErrorCheck::Declare(&pose);
  SkatingCheck::Declare(&skating);
  BalanceCheck::Declare(&balance);
  EXPECT_EQ(Names(limit), (std::set<std::string>{"joint_limit_tolerance_rad"}));
  EXPECT_EQ(Names(speed),
            (std::set<std::string>{"velocity_limit_scale", "max_velocity_frame_fraction"}));
  EXPECT_EQ(Names(collision),
            (std::set<std::string>{"self_collision_depth_m", "self_collision_max_frames"}));
  EXPECT_EQ(Names(pose), (std::set<std::string>{"max_g_mpjpe_m"}));
  EXPECT_EQ(Names(skating), (std::set<std::string>{"max_skating_mps", "skating_height_m"}));
  EXPECT_EQ(Names(balance), (std::set<std::string>{"contact_height_m", "balance_model",
                                                   "balance_margin_m", "balance_min_s"}));
  // The stage declares exactly the union, in check order (no key twice, none lost).
  std::vector<std::string> all;
  for (const ParamDecls* d : {&limit, &speed, &collision, &reach, &pose, &skating, &balance}) {
    for (const curation::ParamSpec& s : d->specs()) all.push_back(s.name);
  }
  const curation::StageInfo* info = Harness().registry().Find("robot_attributes");
  ASSERT_NE(info, nullptr);
  std::vector<std::string> stage;
  for (const curation::ParamSpec& s : info->params.specs()) stage.push_back(s.name);
  EXPECT_EQ(stage, all);
}

TEST(RobotChecks, JointLimitsBlameTheFramesBeyondTolerance) {
  Motion m = Standing();
  const retarget::RobotModel& model = Robot().model;
  const int j = model.JointIndex("left_elbow_joint");
  for (int t = 5; t < 8; ++t) m.traj.q(t, j) = model.joint(j).upper + 0.05;
  Metrics fig;
  const std::optional<CheckDrop> drop =
      RunCheck(JointLimitCheck(ParamsOf<JointLimitCheck>()), m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "joint_limits");
  EXPECT_NE(drop->details.find("left_elbow_joint is 0.0500 rad beyond"), std::string::npos)
      << drop->details;
  ExpectRanges(drop->bad_frames, {{5, 8}});
  EXPECT_NEAR(fig.at("joint_violation_max_rad"), 0.05, 1e-12);
  EXPECT_NEAR(fig.at("joint_violation_frames"), 3.0 / kT, 1e-12);
  // Within a 0.06 rad tolerance: measured the same, not a drop.
  Metrics loose;
  EXPECT_FALSE(RunCheck(
      JointLimitCheck(ParamsOf<JointLimitCheck>("joint_limit_tolerance_rad: 0.06")), m, &loose));
  EXPECT_EQ(loose.at("joint_violation_max_rad"), fig.at("joint_violation_max_rad"));
}

TEST(RobotChecks, JointSpeedBlamesBothStepsOfAOneFrameJump) {
  Motion m = Standing();
  const retarget::RobotModel& model = Robot().model;
  const int j = model.JointIndex("left_knee_joint");
  const double vmax = model.joint(j).velocity;
  // Frame 10 steps by 1.5 vmax / fps and frame 11 steps back: two steps at 1.5x the limit.
  m.traj.q(10, j) += 1.5 * vmax / kFps;
  Metrics fig;
  const std::optional<CheckDrop> drop =
      RunCheck(JointVelocityCheck(ParamsOf<JointVelocityCheck>()), m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "joint_velocity");
  ExpectRanges(drop->bad_frames, {{10, 12}});
  EXPECT_NEAR(fig.at("joint_velocity_max_ratio"), 1.5, 1e-9);
  EXPECT_NEAR(fig.at("joint_velocity_max_radps"), 1.5 * vmax, 1e-9);
  EXPECT_NEAR(fig.at("joint_velocity_over_frac"), 2.0 / (kT - 1), 1e-12);
  // Allowed on up to 10 % of the steps (2 / 29 = 6.9 %), or at twice the limit: kept.
  Metrics f2, f3;
  EXPECT_FALSE(
      RunCheck(JointVelocityCheck(ParamsOf<JointVelocityCheck>("max_velocity_frame_fraction: 0.1")),
               m, &f2));
  EXPECT_FALSE(RunCheck(JointVelocityCheck(ParamsOf<JointVelocityCheck>("velocity_limit_scale: 2")),
                        m, &f3));
  EXPECT_NEAR(f3.at("joint_velocity_max_ratio"), 0.75, 1e-9);
}

TEST(RobotChecks, SelfCollisionCountsTheFramesWithTheHandInTheChest) {
  Motion m = Standing();
  const retarget::RobotModel& model = Robot().model;
  Metrics clear;
  const SelfCollisionCheck check(ParamsOf<SelfCollisionCheck>(), Robot());
  EXPECT_FALSE(RunCheck(check, m, &clear));
  EXPECT_EQ(clear.at("self_collision_frames"), 0);
  EXPECT_LT(clear.at("self_collision_depth_max_m"), 0.0);  // standing: every pair apart
  for (int t = 12; t < 16; ++t) {
    m.traj.q(t, model.JointIndex("left_shoulder_pitch_joint")) = 0.3;
    m.traj.q(t, model.JointIndex("left_shoulder_roll_joint")) = 0.8;
    m.traj.q(t, model.JointIndex("left_shoulder_yaw_joint")) = -1.5;
    m.traj.q(t, model.JointIndex("left_elbow_joint")) = -1.0;
  }
  Metrics fig;
  const std::optional<CheckDrop> drop = RunCheck(check, m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "self_collision");
  ExpectRanges(drop->bad_frames, {{12, 16}});
  EXPECT_EQ(fig.at("self_collision_frames"), 4);
  EXPECT_GT(fig.at("self_collision_depth_max_m"), 0.05);
  // Four frames allowed: kept.
  Metrics allowed;
  EXPECT_FALSE(RunCheck(
      SelfCollisionCheck(ParamsOf<SelfCollisionCheck>("self_collision_max_frames: 4"), Robot()), m,
      &allowed));
}

TEST(RobotChecks, PoseErrorOfARigidlyShiftedTargetIsTheShift) {
  Motion m = Standing();
  m.TargetsOnTheRobot(Eigen::Vector3d(0.12, -0.16, 0.0));  // |shift| = 0.2 m
  const curation::JobResources& r = Harness().resources();
  Metrics fig;
  const std::optional<CheckDrop> drop =
      RunCheck(PoseErrorCheck(ParamsOf<PoseErrorCheck>(), r), m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "pose_error");
  EXPECT_TRUE(drop->bad_frames.empty());  // the whole motion
  EXPECT_NEAR(fig.at("g_mpjpe_m"), 0.2, 1e-12);
  Metrics loose;
  EXPECT_FALSE(
      RunCheck(PoseErrorCheck(ParamsOf<PoseErrorCheck>("max_g_mpjpe_m: 0.25"), r), m, &loose));
}

TEST(RobotChecks, SkatingIsTheSpeedOfTheSolesOnTheFloor) {
  Motion m = Standing();
  for (int t = 0; t < kT; ++t) {
    m.SetFrame(t, testing::StandingPose(Robot(), 0.0, Eigen::Vector3d(0.5 * t / kFps, 0, 0)));
  }
  Metrics fig;
  const std::optional<CheckDrop> drop =
      RunCheck(SkatingCheck(ParamsOf<SkatingCheck>(), Robot()), m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "skating");
  EXPECT_NEAR(fig.at("skating_mps"), 0.5, 1e-9);
  // Lifted 0.1 m: no foot point on the floor, skating undefined, which is not a failure.
  for (int t = 0; t < kT; ++t) {
    m.SetFrame(t, testing::StandingPose(Robot(), 0.0, Eigen::Vector3d(0.5 * t / kFps, 0, 0.1)));
  }
  Metrics air;
  EXPECT_FALSE(RunCheck(SkatingCheck(ParamsOf<SkatingCheck>(), Robot()), m, &air));
  EXPECT_TRUE(std::isnan(air.at("skating_mps")));
}

TEST(RobotChecks, ReachBlamesTheFramesWithAWristTargetFarAway) {
  Motion m = Standing();
  const retarget::KeypointMap& map = Map();
  const std::vector<int> wrists = map.ResolveKeypoints({"human_wrists"});
  ASSERT_EQ(wrists.size(), 2u);
  for (int t = 3; t < 7; ++t) {
    m.targets.mutable_position(t, wrists[0]) += Eigen::Vector3d(10.0, 0, 0);
  }
  testing::ScratchDir scratch("robot_checks_reach");
  curation::JobResources r = Harness().resources();
  r.cache_dir = (scratch.path() / "cache").string();
  r.robot_hash = "robot_checks_test";
  // Targets on the robot's own wrists are reachable within a leaf and a tolerance.
  const ReachCheck check(ParamsOf<ReachCheck>("{reach_samples: 20000, reach_resolution_m: 0.05, "
                                              "reach_tolerance_m: 0.1}"),
                         r);
  Metrics fig;
  const std::optional<CheckDrop> drop = RunCheck(check, m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "unreachable");
  ExpectRanges(drop->bad_frames, {{3, 7}});  // 4 / 30 > max_unreachable_fraction 0.1
  EXPECT_NEAR(fig.at("unreachable_frac"), 4.0 / kT, 1e-12);
  EXPECT_NEAR(fig.at("unreachable_frac_" + map.keypoint(wrists[0]).name), 4.0 / kT, 1e-12);
  EXPECT_EQ(fig.at("unreachable_frac_" + map.keypoint(wrists[1]).name), 0.0);
  // No reach keypoints: nothing measured per keypoint, nothing out of reach.
  Metrics none;
  EXPECT_FALSE(RunCheck(ReachCheck(ParamsOf<ReachCheck>("reach_keypoints: []"), r), m, &none));
  EXPECT_EQ(none.at("unreachable_frac"), 0.0);
}

TEST(RobotChecks, BalanceLeaningOverTheToesIsTheCoMsDistancePastTheToes) {
  const double lean = -0.6;
  Motion m = Standing(lean);
  const retarget::RobotModel& model = Robot().model;
  // The upright stance's front support edge joins the two toe_outer points (x = toe x); the
  // ankle pitch leaves the feet where they are, so the CoM of the lean is outside by
  // c_x − x_toe (its y lies between the feet).
  retarget::RobotData<double> up(model), leaning(model);
  const testing::Standing s0 = testing::StandingPose(Robot(), 0.0);
  const testing::Standing s1 = testing::StandingPose(Robot(), lean);
  retarget::ForwardKinematics(model, s0.p_WR, s0.R_WR, s0.q, &up);
  retarget::ForwardKinematics(model, s1.p_WR, s1.R_WR, s1.q, &leaning);
  const double x_toe = up.p_WP[model.PointIndex("left_toe_outer")].x();
  const double outside = retarget::CenterOfMass(model, leaning).x() - x_toe;
  ASSERT_GT(outside, 0.1);
  Metrics fig;
  const BalanceCheck check(ParamsOf<BalanceCheck>(
      "{balance_model: static, balance_margin_m: 0.05, balance_min_s: 0.5}"));
  const std::optional<CheckDrop> drop = RunCheck(check, m, &fig);
  ASSERT_TRUE(drop.has_value());
  EXPECT_EQ(drop->reason, "balance");
  ExpectRanges(drop->bad_frames, {{0, kT}});
  EXPECT_NEAR(fig.at("com_outside_max_m"), outside, 1e-9);
  EXPECT_DOUBLE_EQ(fig.at("balance_support_frac"), 1.0);
  EXPECT_NEAR(fig.at("balance_outside_max_s"), kT / kFps, 1e-12);
  // Upright: inside, kept.
  Metrics upright;
  EXPECT_FALSE(RunCheck(check, Standing(0.0), &upright));
  EXPECT_LT(upright.at("com_outside_max_m"), 0.0);
}

}  // namespace
}  // namespace ikeer::filters
