// Stage `ik_init` on synthetic SMPL-X motion written here (a speaker standing, gesturing with
// both arms, swaying, and lifting the right foot once). Oracles: the robot's own FK against
// the robot.yaml sole points (soles on the floor where the feet are planted), the human FK
// (root orientation inherited), the URDF limits, a cold start in the middle of the sequence
// (no flips), and re-running (determinism).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/params.h"
#include "curation/core/sequence.h"
#include "curation/core/stage.h"
#include "curation/core/stage_registry.h"
#include "io/error.h"
#include "retarget/ground_contact.h"
#include "retarget/human_fk.h"
#include "retarget/human_scaling.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/keypoint_tasks.h"
#include "retarget/retarget_setup.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/root_smoothing.h"
#include "retarget/stages/ik_init_stage.h"

namespace ikeer::retarget {
namespace {

using ikeer::testing::ReadTextFile;
using ikeer::testing::ScratchDir;
using ikeer::testing::SourceDir;
using ikeer::testing::WriteTextFile;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr int kLiftBegin = 200;  // the right foot is off the floor around [215, 245)
constexpr int kLiftEnd = 260;

std::shared_ptr<const RobotDescription> G1() {
  static const auto g1 = std::make_shared<const RobotDescription>(
      LoadRobotDescription(SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml"));
  return g1;
}

// A standing speaker, SMPL-X frame and conventions (axis-angle per joint, trans in metres):
// pelvis and spine sway a little, both arms gesture (shoulders, elbows, wrists), the feet stay
// planted except for one right-foot lift (hip and knee flex, the ankle keeps the sole level).
io::SmplxMotion GestureMotion(int frames) {
  io::SmplxMotion m;
  m.fps = 30.0;
  m.poses = Eigen::MatrixXd::Zero(frames, 165);
  m.trans = Eigen::MatrixXd::Zero(frames, 3);
  m.betas = Eigen::VectorXd::Zero(300);
  auto set = [&](int t, int j, double x, double y, double z) {
    m.poses(t, 3 * j) = x;
    m.poses(t, 3 * j + 1) = y;
    m.poses(t, 3 * j + 2) = z;
  };
  for (int t = 0; t < frames; ++t) {
    const double s = t / m.fps;
    m.trans.row(t) << 0.005 * std::sin(0.7 * s), 1.30, 0.004 * std::sin(0.5 * s);
    set(t, 0, 0.03 * std::sin(0.4 * s), 0.1 * std::sin(0.3 * s), 0.02 * std::sin(0.5 * s));
    set(t, 3, 0.05 * std::sin(0.9 * s), 0.05 * std::sin(0.6 * s), 0.0);
    set(t, 6, 0.04 * std::sin(1.1 * s), 0.0, 0.03 * std::sin(0.8 * s));
    set(t, 9, 0.03 * std::sin(1.3 * s), 0.04 * std::sin(0.7 * s), 0.0);
    // Arms: from the T-pose down to the sides (about the forward axis), gesturing.
    set(t, 16, 0.2 * std::sin(1.7 * s), 0.1 * std::sin(1.1 * s), -1.2 + 0.4 * std::sin(2.1 * s));
    set(t, 17, 0.15 * std::sin(1.9 * s), -0.1 * std::sin(1.3 * s),
        1.2 - 0.4 * std::sin(1.8 * s + 1.0));
    set(t, 18, 0.0, -(0.6 + 0.4 * std::sin(2.5 * s)), 0.0);
    set(t, 19, 0.0, 0.6 + 0.4 * std::sin(2.3 * s + 0.5), 0.0);
    set(t, 20, 0.3 * std::sin(3.1 * s), 0.2 * std::sin(2.7 * s), 0.2 * std::sin(1.9 * s));
    set(t, 21, 0.3 * std::sin(2.9 * s), 0.2 * std::sin(2.2 * s), 0.2 * std::sin(1.7 * s));
    if (t >= kLiftBegin && t < kLiftEnd) {
      double u = std::sin(kPi * (t - kLiftBegin) / (kLiftEnd - kLiftBegin));
      u *= u;
      set(t, 2, -0.6 * u, 0.0, 0.0);  // right hip flexes (thigh forward)
      set(t, 5, 1.0 * u, 0.0, 0.0);   // right knee flexes
      set(t, 8, -0.4 * u, 0.0, 0.0);  // right ankle keeps the foot level
    }
  }
  return m;
}

// The shipped G1 map with the default contact rule: the job's retarget section.
std::shared_ptr<const RetargetSetup> G1Setup() {
  static const auto setup = [] {
    auto s = std::make_shared<RetargetSetup>();
    s->keypoint_map_file = (SourceDir() / "configs/keypoint_maps/g1_smplx.yaml").string();
    s->map = KeypointMap::Load(s->keypoint_map_file, *G1());
    return s;
  }();
  return setup;
}

// What load -> human_fk -> retarget_targets leave in the record.
curation::Sequence MakeSequence(const io::SmplxMotion& motion) {
  curation::Sequence seq;
  seq.ref.id = "synthetic";
  seq.motion = motion;
  seq.human = ComputeHumanKeypoints(motion, SmplxSkeleton::Neutral(), HumanFkOptions::BodyOnly());
  seq.retarget = ComputeRetargetInputs(*G1Setup(), *seq.human);
  return seq;
}

curation::JobResources Resources(const std::string& config_dir) {
  curation::JobResources r;
  r.robot = G1();
  r.retarget = G1Setup();
  r.config_dir = config_dir;
  return r;
}

std::string ConfigsDir() { return (SourceDir() / "configs").string(); }

std::unique_ptr<curation::Stage> MakeStage(
    const curation::JobResources& resources,
    const std::vector<std::pair<std::string, curation::ParamValue>>& set = {}) {
  const curation::StageInfo info = IkInitStageInfo();
  curation::Params p = curation::DefaultParams(info.params);
  for (const auto& [name, value] : set) p.Set(name, value, true);
  return info.create(p, resources);
}

// A stage run whose outputs later tests reuse (the sequence is solved once).
struct Solved {
  curation::Sequence seq;
  curation::StageResult result;
  double cpu_seconds = 0.0;
};

const Solved& GestureRun() {
  static const Solved* solved = [] {
    auto* s = new Solved;
    s->seq = MakeSequence(GestureMotion(300));
    auto stage = MakeStage(Resources(ConfigsDir()));
    const std::clock_t c0 = std::clock();
    s->result = stage->Process(s->seq);
    s->cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    return s;
  }();
  return *solved;
}

TEST(IkInitStageTest, IsRegisteredAsABuiltinThatNeedsHumanFk) {
  curation::StageRegistry registry;
  curation::RegisterBuiltinStages(&registry);
  const curation::StageInfo* info = registry.Find("ik_init");
  ASSERT_NE(info, nullptr);
  EXPECT_THAT(info->default_needs, ::testing::ElementsAre("retarget_targets"));
  // The map and the contact rule are the job's (`retarget:`), shared by every stage.
  EXPECT_EQ(info->params.Find("keypoint_map"), nullptr);
  EXPECT_NE(info->params.MovedTo("keypoint_map"), nullptr);
  EXPECT_NE(info->params.MovedTo("contact_max_step_m"), nullptr);
  EXPECT_NE(info->params.Find("max_iterations"), nullptr);
}

TEST(IkInitStageTest, FillsTheRobotTrajectoryAndMetrics) {
  const Solved& run = GestureRun();
  ASSERT_EQ(run.result.decision, curation::Decision::kKeep) << run.result.details;
  const RobotTrajectory& robot = run.seq.robot;
  const int T = 300;
  EXPECT_EQ(robot.fps, 30.0);
  ASSERT_EQ(robot.frames(), T);
  EXPECT_EQ(robot.p_WR.rows(), T);
  EXPECT_EQ(robot.p_WR.cols(), 3);
  EXPECT_EQ(robot.R_WR.size(), static_cast<size_t>(T));
  EXPECT_EQ(robot.q.cols(), 29);
  ASSERT_EQ(robot.contacts.rows(), T);
  ASSERT_EQ(robot.contacts.cols(), 2);
  const curation::Metrics& m = run.result.metrics;
  for (const char* key : {"pos_err_mean_m", "pos_err_max_m", "rot_err_mean_rad", "rot_err_max_rad",
                          "iterations_mean", "iterations_max", "unusable_frames"}) {
    EXPECT_EQ(m.count(key), 1u) << key;
  }
  EXPECT_EQ(m.at("unusable_frames"), 0.0);
  // The G1 cannot copy the human exactly (shorter limbs are scaled away, but its joints and
  // calibration differ): a few centimetres on average is the expected size of the residual.
  EXPECT_LT(m.at("pos_err_mean_m"), 0.04);
  EXPECT_LT(m.at("pos_err_max_m"), 0.08);
  EXPECT_LT(m.at("rot_err_mean_rad"), 0.1);
  std::printf("[ ik_init ] %d frames in %.3f s CPU: %.0f frames/s; mean %.2f iterations/frame\n", T,
              run.cpu_seconds, T / run.cpu_seconds, m.at("iterations_mean"));
}

// The root orientation is the human pelvis's, low-passed (retarget.root_smoothing_s, default
// 0.2 s: root_smoothing.h): exactly the smoothed one, and within a degree of the raw one on
// this smooth gesture motion.
TEST(IkInitStageTest, RootOrientationIsInheritedFromTheHuman) {
  const Solved& run = GestureRun();
  const std::vector<Eigen::Matrix3d> smoothed =
      SmoothRootOrientation(*run.seq.human, 0, RootSmoothingHalfWidth(0.2, run.seq.human->fps()));
  for (int t = 0; t < run.seq.robot.frames(); ++t) {
    const Eigen::Matrix3d R = run.seq.robot.R_WR[static_cast<size_t>(t)].toRotationMatrix();
    EXPECT_LT((R - smoothed[static_cast<size_t>(t)]).norm(), 1e-12) << t;
    EXPECT_LT((R - run.seq.human->orientation(t, 0)).norm(), 0.02) << t;
  }
}

// Robot FK, robot.yaml's sole points: where the human foot is planted, the robot's sole is on
// the floor z = 0 — typically within millimetres, and always within the contact rule's height
// band (a foot counts as planted up to 2.5 cm above its level, e.g. while it is set down).
TEST(IkInitStageTest, SolesMeetTheGroundWhereTheFeetArePlanted) {
  const Solved& run = GestureRun();
  const RobotDescription& g1 = *G1();
  RobotData<double> data(g1.model);
  std::vector<double> heights;
  for (int t = 0; t < run.seq.robot.frames(); ++t) {
    const Eigen::Vector3d p_WR = run.seq.robot.p_WR.row(t).transpose();
    ForwardKinematics(g1.model, p_WR, run.seq.robot.R_WR[static_cast<size_t>(t)].toRotationMatrix(),
                      run.seq.robot.q.row(t).transpose().eval(), &data);
    for (int side = 0; side < 2; ++side) {
      if (run.seq.robot.contacts(t, side) < 0.5) continue;
      double lowest = 1e9;
      for (int p : g1.foot(side == 0 ? "left" : "right").contact_points) {
        lowest = std::min(lowest, data.p_WP[static_cast<size_t>(p)].z());
      }
      EXPECT_LT(std::abs(lowest), 0.025 + 0.005) << "frame " << t << " side " << side;
      heights.push_back(std::abs(lowest));
    }
  }
  ASSERT_GT(heights.size(), 400u);
  std::sort(heights.begin(), heights.end());
  EXPECT_LT(heights[heights.size() / 2], 0.005);
}

TEST(IkInitStageTest, ContactsFollowTheHumanFeet) {
  const Solved& run = GestureRun();
  const Eigen::MatrixXd& c = run.seq.robot.contacts;
  EXPECT_EQ(c.col(0).sum(), c.rows());                           // the left foot never moves
  for (int t = 220; t < 240; ++t) EXPECT_EQ(c(t, 1), 0.0) << t;  // right foot up
  for (int t = 0; t < kLiftBegin; ++t) EXPECT_EQ(c(t, 1), 1.0) << t;
}

TEST(IkInitStageTest, JointLimitsAreNeverViolated) {
  // Wild human poses (up to 2.5 rad per joint axis), far outside what the robot can follow.
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  io::SmplxMotion motion = GestureMotion(60);
  for (int t = 0; t < motion.frames(); ++t) {
    for (int i = 3; i < 66; ++i) motion.poses(t, i) = u(rng);
  }
  curation::Sequence seq = MakeSequence(motion);
  auto stage = MakeStage(Resources(ConfigsDir()));
  ASSERT_EQ(stage->Process(seq).decision, curation::Decision::kKeep);
  const Eigen::VectorXd lo = G1()->model.lower_limits();
  const Eigen::VectorXd hi = G1()->model.upper_limits();
  int at_bound = 0;
  for (int t = 0; t < seq.robot.frames(); ++t) {
    for (int j = 0; j < 29; ++j) {
      EXPECT_GE(seq.robot.q(t, j), lo(j)) << t << " " << G1()->model.joint(j).name;
      EXPECT_LE(seq.robot.q(t, j), hi(j)) << t << " " << G1()->model.joint(j).name;
      at_bound += (seq.robot.q(t, j) == lo(j) || seq.robot.q(t, j) == hi(j)) ? 1 : 0;
    }
  }
  EXPECT_GT(at_bound, 60);
}

// No flips: a solve started cold in the middle of the sequence lands on the same poses as the
// full solve warm-started from frame 0. The tolerance, 1e-3 rad (0.06 deg), bounds what the
// previous-frame regulariser can leave behind: its pull on a frame is w_reg / (keypoint
// stiffness) ~ 1e-4 of the frame-to-frame change (~1e-2 rad), i.e. ~1e-6 rad, plus the
// solver's convergence tolerance; a flip (another IK branch) differs by tenths of a radian.
TEST(IkInitStageTest, NoFlipsWhenStartingMidSequence) {
  const KeypointMap map =
      KeypointMap::Load(SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", *G1());
  const curation::Sequence seq = MakeSequence(GestureMotion(300));
  const HumanKeypoints& human = *seq.human;
  const FootContacts contacts = DetectFootContacts(human);
  const RetargetTargets targets =
      ComputeRetargetTargets(map, ComputeHumanScaling(map, human.skeleton()), human, contacts);
  IkSolver solver(G1()->model, IkTasksFromMap(map, "ik_init"), IkOptions{});
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(29);
  const IkSequence full = SolveIkSequence(&solver, targets, 0, 300, zero);
  for (const int begin : {100, 50, 220}) {
    const IkSequence part =
        SolveIkSequence(&solver, targets, begin, std::min(begin + 100, 300), zero);
    const double diff =
        (part.trajectory.q - full.trajectory.q.middleRows(begin, part.trajectory.frames()))
            .cwiseAbs()
            .maxCoeff();
    const double root =
        (part.trajectory.p_WR - full.trajectory.p_WR.middleRows(begin, part.trajectory.frames()))
            .cwiseAbs()
            .maxCoeff();
    std::printf("[ ik_init ] cold start at frame %d: max joint difference %.2g rad, root %.2g m\n",
                begin, diff, root);
    EXPECT_LT(diff, 1e-3) << "cold start at frame " << begin;
    EXPECT_LT(root, 1e-3) << "cold start at frame " << begin;
  }
  // And the part solve is a real cold start: the first frame starts from zero, far away.
  EXPECT_GT(full.trajectory.q.row(100).cwiseAbs().maxCoeff(), 0.3);
}

TEST(IkInitStageTest, IsDeterministic) {
  const Solved& run = GestureRun();
  curation::Sequence again = MakeSequence(GestureMotion(300));
  auto stage = MakeStage(Resources(ConfigsDir()));
  const curation::StageResult r = stage->Process(again);
  EXPECT_TRUE(again.robot.q == run.seq.robot.q);
  EXPECT_TRUE(again.robot.p_WR == run.seq.robot.p_WR);
  EXPECT_TRUE(r.metrics == run.result.metrics);
  // The same instance, run again (its Ceres problem is reused).
  curation::Sequence third = MakeSequence(GestureMotion(300));
  stage->Process(third);
  EXPECT_TRUE(third.robot.q == run.seq.robot.q);
}

TEST(IkInitStageTest, NeedsARobotAndTheRetargetInputs) {
  curation::JobResources no_robot;
  no_robot.config_dir = ConfigsDir();
  EXPECT_THROW(MakeStage(no_robot), Error);
  auto stage = MakeStage(Resources(ConfigsDir()));
  curation::Sequence seq;
  seq.motion = GestureMotion(10);
  const curation::StageResult r = stage->Process(seq);
  EXPECT_EQ(r.decision, curation::Decision::kFail);
  EXPECT_EQ(r.reason, "no_targets");
}

// Speed on a demo-like sequence (30 s at 30 fps, every frame through the whole stage).
TEST(IkInitStageTest, ReportsSpeedOnADemoLikeSequence) {
  curation::Sequence seq = MakeSequence(GestureMotion(900));
  auto stage = MakeStage(Resources(ConfigsDir()));
  const std::clock_t c0 = std::clock();
  const curation::StageResult r = stage->Process(seq);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  ASSERT_EQ(r.decision, curation::Decision::kKeep);
  std::printf("[ ik_init ] 900 frames: %.3f s CPU -> %.0f frames/s (one core)\n", cpu, 900 / cpu);
  RecordProperty("frames_per_cpu_second", static_cast<int>(900 / cpu));
}

}  // namespace
}  // namespace ikeer::retarget
