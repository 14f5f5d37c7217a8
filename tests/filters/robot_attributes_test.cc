// Stage `robot_attributes` on the clean demo sequences carried through ik_init (kept), on one
// of them changed so exactly one check must fail (each reason, with its bad frames), and on a
// standing G1 written here whose feet, sole points and support polygon are known by hand
// (balance, skating). Oracles: the constructed defects (a joint pushed 0.1 rad past its URDF
// limit, a 1.5 rad one-frame spike, a forearm swung through the chest, a root lifted 1 m off
// its targets, a root shifted 0.25 m, a body sliding at 0.5 m/s, a body leaning over its toes),
// the hand-derived support polygon of two flat feet (robot.yaml sole points), the rigid
// rotation of the upper body's mass about the ankle axis (URDF masses), and the triangle
// inequality for shifted keypoints.
#include "filters/robot_attributes_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/g1_fixture.h"
#include "common/run_fixture.h"
#include "common/stage_harness.h"
#include "common/test_util.h"
#include "curation/core/diagnostics.h"
#include "curation/core/params.h"
#include "curation/core/sequence.h"
#include "filters/balance.h"
#include "io/beat2_corpus.h"
#include "io/error.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/support_polygon.h"

namespace ikeer::filters {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::FrameRange;
using curation::Sequence;
using curation::StageResult;

// Reachability off: for the checks before it (its own test leaves it on).
const std::vector<std::string> kNoReach = {"reach_keypoints=[]"};

class RobotAttributesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    harness_ = new testing::StageHarness;
    // The harness's resources plus a cache folder, so the reachability maps are sampled once
    // for the whole suite and loaded from the cache by every later stage instance.
    scratch_ = new testing::ScratchDir("robot_attributes");
    resources_ = new curation::JobResources(harness_->resources());
    resources_->cache_dir = (scratch_->path() / "cache").string();
    resources_->robot_hash = "robot_attributes_test";
    // Every sequence the demo corpus calls clean, through load, human_fk and ik_init.
    const fs::path corpus = testing::DemoCorpus(4, 8, 11);
    const auto defects = nlohmann::json::parse(testing::ReadTextFile(corpus / "defects.json"));
    clean_all_ = new std::vector<Sequence>;
    const io::Beat2Corpus listing = io::Beat2Corpus::Open(corpus.string());
    for (const io::SequenceRef& ref : listing.sequences()) {
      for (const auto& d : defects["sequences"]) {
        if (d["id"] != ref.id || d.value("defect", "clean") != "clean") continue;
        Sequence seq;
        seq.ref = ref;
        for (const char* stage : {"load", "human_fk", "retarget_targets", "ik_init"}) {
          const StageResult r = harness_->Make(stage)->Process(seq);
          EXPECT_EQ(r.decision, Decision::kKeep) << ref.id << " " << stage << ": " << r.details;
        }
        clean_all_->push_back(std::move(seq));
      }
    }
    ASSERT_GE(clean_all_->size(), 2u);
    clean_ = &clean_all_->front();
  }
  static void TearDownTestSuite() {
    delete clean_all_;
    delete resources_;
    delete scratch_;
    delete harness_;
    clean_ = nullptr;
  }

  // The stage with its defaults and `overrides` ("param=yaml value") applied and validated.
  static std::unique_ptr<curation::Stage> Make(const std::vector<std::string>& overrides) {
    const curation::StageInfo* info = harness_->registry().Find("robot_attributes");
    EXPECT_NE(info, nullptr);
    curation::Params p = curation::DefaultParams(info->params);
    if (!overrides.empty()) {
      YAML::Node n;
      for (const std::string& o : overrides) {
        const size_t eq = o.find('=');
        n[o.substr(0, eq)] = YAML::Load(o.substr(eq + 1));
      }
      curation::Diagnostics d;
      p = curation::ResolveParams(info->params, n, "robot_attributes", &d);
      d.ThrowIfAny();
    }
    return info->create(p, *resources_);
  }
  static StageResult Run(Sequence seq, const std::vector<std::string>& overrides = {}) {
    return Make(overrides)->Process(seq);
  }
  static const retarget::RobotDescription& G1() { return *harness_->resources().robot; }
  static const retarget::RobotModel& Model() { return G1().model; }
  static int T() { return clean_->robot.frames(); }

  static testing::StageHarness* harness_;
  static testing::ScratchDir* scratch_;
  static curation::JobResources* resources_;
  static std::vector<Sequence>* clean_all_;
  static const Sequence* clean_;
};
testing::StageHarness* RobotAttributesTest::harness_ = nullptr;
testing::ScratchDir* RobotAttributesTest::scratch_ = nullptr;
curation::JobResources* RobotAttributesTest::resources_ = nullptr;
std::vector<Sequence>* RobotAttributesTest::clean_all_ = nullptr;
const Sequence* RobotAttributesTest::clean_ = nullptr;

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void ExpectRanges(const std::vector<FrameRange>& got, const std::vector<FrameRange>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].begin, want[i].begin) << "range " << i;
    EXPECT_EQ(got[i].end, want[i].end) << "range " << i;
  }
}

// The G1 zero pose with the left hand inside the chest (collision_model_test derives it).
Eigen::VectorXd HandInChest(const retarget::RobotModel& model) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
  q(model.JointIndex("left_shoulder_pitch_joint")) = 0.3;
  q(model.JointIndex("left_shoulder_roll_joint")) = 0.8;
  q(model.JointIndex("left_shoulder_yaw_joint")) = -1.5;
  q(model.JointIndex("left_elbow_joint")) = -1.0;
  return q;
}

TEST_F(RobotAttributesTest, CleanDemoSequencesAreKeptWithTheirMetrics) {
  for (const Sequence& seq : *clean_all_) {
    ASSERT_GT(seq.robot.frames(), 100);
    const StageResult r = Run(seq);
    EXPECT_EQ(r.decision, Decision::kKeep) << seq.ref.id << " " << r.reason << ": " << r.details;
    std::printf("%s:\n", seq.ref.id.c_str());
    for (const auto& [k, v] : r.metrics) std::printf("  %-36s %.5g\n", k.c_str(), v);
    for (const char* key :
         {"joint_violation_max_rad", "joint_velocity_max_ratio", "self_collision_depth_max_m",
          "unreachable_frac", "unreachable_frac_left_wrist", "unreachable_frac_right_wrist",
          "g_mpjpe_m", "skating_mps", "balance_support_frac", "com_outside_max_m",
          "balance_outside_max_s"}) {
      EXPECT_EQ(r.metrics.count(key), 1u) << key;
    }
    // G_MPJPE is the number retarget_metrics reports (same keypoints, same targets).
    const curation::Metrics reported = harness_->Measure(seq);
    EXPECT_NEAR(r.metrics.at("g_mpjpe_m"), reported.at("g_mpjpe_m"), 1e-12);
    EXPECT_LE(r.metrics.at("joint_violation_max_rad"), 1e-9);  // ik_init is bounded
  }
}

TEST_F(RobotAttributesTest, JointPushedBeyondItsLimit) {
  Sequence seq = *clean_;
  const int j = Model().JointIndex("left_elbow_joint");
  for (int t = 50; t < 60; ++t) seq.robot.q(t, j) = Model().joint(j).upper + 0.1;
  const StageResult r = Run(seq, kNoReach);
  ASSERT_EQ(r.decision, Decision::kDrop);
  EXPECT_EQ(r.reason, "joint_limits");
  EXPECT_NEAR(r.metrics.at("joint_violation_max_rad"), 0.1, 1e-12);
  EXPECT_NE(r.details.find("left_elbow_joint"), std::string::npos) << r.details;
  ExpectRanges(r.bad_frames, {{50, 60}});
  // Within a tolerance wider than the push, the check passes.
  const StageResult lenient = Run(seq, Concat(kNoReach, {"joint_limit_tolerance_rad=0.11"}));
  EXPECT_NE(lenient.reason, "joint_limits");
}

TEST_F(RobotAttributesTest, OneFrameJumpBreaksTheVelocityLimit) {
  // Wrist roll (URDF velocity 37 rad/s, range +-1.97): a 1.5 rad spike on one frame at 30 fps
  // is 45 rad/s into and out of frame 100, i.e. 45 / 37 = 1.216 x the limit on frames 100, 101.
  Sequence seq = *clean_;
  const int j = Model().JointIndex("left_wrist_roll_joint");
  ASSERT_NEAR(Model().joint(j).velocity, 37.0, 1e-12);
  const double q0 = seq.robot.q(100, j);
  seq.robot.q(100, j) = q0 > 0 ? q0 - 1.5 : q0 + 1.5;
  ASSERT_DOUBLE_EQ(seq.robot.fps, 30.0);
  const StageResult r = Run(seq, kNoReach);
  ASSERT_EQ(r.decision, Decision::kDrop) << r.details;
  EXPECT_EQ(r.reason, "joint_velocity");
  EXPECT_NEAR(r.metrics.at("joint_velocity_max_ratio"),
              std::abs(seq.robot.q(100, j) - clean_->robot.q(99, j)) * 30.0 / 37.0, 0.05);
  EXPECT_GT(r.metrics.at("joint_velocity_max_ratio"), 1.0);
  EXPECT_NE(r.details.find("left_wrist_roll_joint"), std::string::npos) << r.details;
  ExpectRanges(r.bad_frames, {{100, 102}});
  // A limit scaled above the jump, or a tolerated fraction above 2 frames, keeps it.
  EXPECT_EQ(Run(seq, Concat(kNoReach, {"velocity_limit_scale=1.4"})).decision, Decision::kKeep);
  EXPECT_EQ(Run(seq, Concat(kNoReach, {"max_velocity_frame_fraction=0.05"})).decision,
            Decision::kKeep);
}

TEST_F(RobotAttributesTest, ForearmThroughTheChestSelfCollides) {
  // Frames [80, 100): the left hand driven into the chest (the pose of collision_model_test,
  // depth ~0.12 m). The jump into it is not what is tested here.
  Sequence seq = *clean_;
  const Eigen::VectorXd pose = HandInChest(Model());
  for (int t = 80; t < 100; ++t) seq.robot.q.row(t) = pose.transpose();
  const std::vector<std::string> relax = Concat(kNoReach, {"velocity_limit_scale=100"});
  const StageResult r = Run(seq, relax);
  ASSERT_EQ(r.decision, Decision::kDrop) << r.details;
  EXPECT_EQ(r.reason, "self_collision");
  EXPECT_GT(r.metrics.at("self_collision_depth_max_m"), 0.05);
  EXPECT_EQ(r.metrics.at("self_collision_frames"), 20);
  EXPECT_NE(r.details.find("torso_link"), std::string::npos) << r.details;
  EXPECT_NE(r.details.find("left_"), std::string::npos) << r.details;
  ExpectRanges(r.bad_frames, {{80, 100}});
  // Allowing 20 colliding frames keeps it (for this check).
  EXPECT_NE(Run(seq, Concat(relax, {"self_collision_max_frames=20"})).reason, "self_collision");
}

TEST_F(RobotAttributesTest, WristTargetsOutOfReachWhenTheRootIsLifted) {
  // The root 1 m above where ik_init put it on frames [100, 140): the wrist targets are then
  // ~1.2 m below the pelvis in its own frame, far beyond the G1's arm (< 0.6 m from shoulder
  // to hand). 40 of T frames (> 10 %) out of reach.
  Sequence seq = *clean_;
  for (int t = 100; t < 140; ++t) seq.robot.p_WR(t, 2) += 1.0;
  ASSERT_GT(40.0 / T(), 0.1);
  const StageResult r = Run(seq);
  ASSERT_EQ(r.decision, Decision::kDrop) << r.details;
  EXPECT_EQ(r.reason, "unreachable");
  const double before = Run(*clean_).metrics.at("unreachable_frac");
  EXPECT_GE(r.metrics.at("unreachable_frac"), 40.0 / T());
  EXPECT_LE(r.metrics.at("unreachable_frac"), 40.0 / T() + before + 1e-12);
  EXPECT_NE(r.details.find("wrist"), std::string::npos) << r.details;
  ASSERT_FALSE(r.bad_frames.empty());
  bool covers = false;
  for (const FrameRange& b : r.bad_frames) covers |= b.begin <= 100 && b.end >= 140;
  EXPECT_TRUE(covers);
}

TEST_F(RobotAttributesTest, ShiftedRootGivesPoseError) {
  // Every tracked keypoint moves 0.25 m with the root, so by the triangle inequality G_MPJPE
  // lies within the clean G_MPJPE of 0.25 m.
  Sequence seq = *clean_;
  seq.robot.p_WR.col(0).array() += 0.25;
  const double e0 = Run(*clean_).metrics.at("g_mpjpe_m");
  const StageResult r = Run(seq, kNoReach);
  ASSERT_EQ(r.decision, Decision::kDrop) << r.details;
  EXPECT_EQ(r.reason, "pose_error");
  EXPECT_GE(r.metrics.at("g_mpjpe_m"), 0.25 - e0);
  EXPECT_LE(r.metrics.at("g_mpjpe_m"), 0.25 + e0);
  EXPECT_TRUE(r.bad_frames.empty());  // a whole-sequence reason
}

// A G1 standing in the zero pose except for both ankle pitches = `lean` (the body tips over
// flat feet), its soles on z = 0, root moved by `offset_W` on top. The foot stays where it is
// in the upright pose: X_WR = X_WF(upright) · X_RF(q)⁻¹.
using testing::Standing;
Standing StandingG1(const retarget::RobotDescription& g1, double lean,
                    const Eigen::Vector3d& offset_W = Eigen::Vector3d::Zero()) {
  return testing::StandingPose(g1, lean, offset_W);
}

void SetFrame(Sequence* seq, int t, const Standing& s) {
  seq->robot.p_WR.row(t) = s.p_WR.transpose();
  seq->robot.R_WR[t] = Eigen::Quaterniond(s.R_WR);
  seq->robot.q.row(t) = s.q.transpose();
}

// The checks the constructed standing robot does not track the human for.
const std::vector<std::string> kStandingRelax = {"reach_keypoints=[]", "max_g_mpjpe_m=10"};

TEST_F(RobotAttributesTest, StandingStillIsKeptAndSlidingFeetSkate) {
  Sequence seq = *clean_;
  const double fps = seq.robot.fps;
  for (int t = 0; t < T(); ++t) SetFrame(&seq, t, StandingG1(G1(), 0.0));
  const StageResult still = Run(seq, kStandingRelax);
  EXPECT_EQ(still.decision, Decision::kKeep) << still.reason << ": " << still.details;
  EXPECT_NEAR(still.metrics.at("skating_mps"), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(still.metrics.at("balance_support_frac"), 1.0);
  EXPECT_LT(still.metrics.at("com_outside_max_m"), 0.0);  // inside the support polygon
  // The whole body slides along x at 0.5 m/s with the soles on the floor: every toe and heel
  // point moves 0.5 m/s horizontally on every frame, so the skating velocity is 0.5.
  for (int t = 0; t < T(); ++t) {
    SetFrame(&seq, t, StandingG1(G1(), 0.0, Eigen::Vector3d(0.5 * t / fps, 0, 0)));
  }
  const StageResult slide = Run(seq, kStandingRelax);
  ASSERT_EQ(slide.decision, Decision::kDrop);
  EXPECT_EQ(slide.reason, "skating");
  EXPECT_NEAR(slide.metrics.at("skating_mps"), 0.5, 1e-9);
  // Lifted 0.1 m: never on the floor, skating undefined (NaN), which is not a failure. The
  // retargeting labelled no foot in contact, so nothing supports the robot either.
  for (int t = 0; t < T(); ++t) {
    SetFrame(&seq, t, StandingG1(G1(), 0.0, Eigen::Vector3d(0.5 * t / fps, 0, 0.1)));
  }
  seq.robot.contacts = Eigen::MatrixXd::Zero(T(), 2);
  const StageResult air = Run(seq, kStandingRelax);
  EXPECT_EQ(air.decision, Decision::kKeep) << air.reason << ": " << air.details;
  EXPECT_TRUE(std::isnan(air.metrics.at("skating_mps")));
  EXPECT_DOUBLE_EQ(air.metrics.at("balance_support_frac"), 0.0);
  EXPECT_TRUE(std::isnan(air.metrics.at("com_outside_max_m")));
  EXPECT_TRUE(std::isnan(air.metrics.at("zmp_margin_max_m")));
  // Without contact labels at all, support falls back to the sole height (2.5 mm): none either.
  seq.robot.contacts.resize(0, 0);
  EXPECT_DOUBLE_EQ(Run(seq, kStandingRelax).metrics.at("balance_support_frac"), 0.0);
}

TEST_F(RobotAttributesTest, LeaningOverTheToesLosesBalance) {
  const retarget::RobotModel& model = Model();
  // Hand-derived support polygon of the upright G1: both feet flat, so the hull of the eight
  // robot.yaml sole points; its front edge joins the two toe_outer points (x = toe x).
  retarget::RobotData<double> data(model);
  const Standing up = StandingG1(G1(), 0.0);
  retarget::ForwardKinematics(model, up.p_WR, up.R_WR, up.q, &data);
  const double x_toe = data.p_WP[model.PointIndex("left_toe_outer")].x();
  EXPECT_NEAR(data.p_WP[model.PointIndex("right_toe_outer")].x(), x_toe, 1e-9);
  const double y_left = data.p_WP[model.PointIndex("left_toe_outer")].y();
  const double y_right = data.p_WP[model.PointIndex("right_toe_outer")].y();
  const Eigen::Vector3d com_up = retarget::CenterOfMass(model, data);

  // Leaning: ankle pitch a tips everything above the ankle pitch joints rigidly about their
  // common axis (both at the same x and z, axis y) while the feet (ankle_pitch + ankle_roll
  // links) stay. So with M the total mass and m_f, c_f the feet's mass and CoM,
  //   c_lean = (m_f c_f + (M − m_f) (p + R (c_upper − p))) / M,
  // c_upper = (M c_up − m_f c_f) / (M − m_f), p the ankle pivot, R the upper body's rotation.
  const double a = -0.6;  // forward lean (ankle pitch < 0 tips the shank forward)
  const Standing lean = StandingG1(G1(), a);
  retarget::ForwardKinematics(model, lean.p_WR, lean.R_WR, lean.q, &data);
  const Eigen::Vector3d com = retarget::CenterOfMass(model, data);
  {
    // Independent: masses from the URDF figures, geometry from the upright pose.
    retarget::RobotData<double> d0(model);
    retarget::ForwardKinematics(model, up.p_WR, up.R_WR, up.q, &d0);
    double m_feet = 0;
    Eigen::Vector3d moment_feet = Eigen::Vector3d::Zero();
    for (const char* side : {"left", "right"}) {
      for (const char* link : {"ankle_pitch_link", "ankle_roll_link"}) {
        const int f = model.FrameIndex(std::string(side) + "_" + link);
        const int b = model.frame(f).body;
        m_feet += model.body(b).mass;
        moment_feet += model.body(b).mass * (d0.X_WB[b] * model.body(b).p_BBcm);
      }
    }
    const double M = model.total_mass();
    const Eigen::Vector3d c_feet = moment_feet / m_feet;
    const Eigen::Vector3d c_upper = (M * com_up - moment_feet) / (M - m_feet);
    const Eigen::Vector3d pivot =
        d0.X_WB[model.frame(model.FrameIndex("left_ankle_pitch_link")).body].p;
    // The upper body's rotation in W: the leaning root's relative to the upright root.
    const Eigen::Matrix3d R = lean.R_WR * up.R_WR.transpose();
    const Eigen::Vector3d c_upper_lean = pivot + R * (c_upper - pivot);
    const Eigen::Vector3d expected = (m_feet * c_feet + (M - m_feet) * c_upper_lean) / M;
    EXPECT_NEAR((com - expected).norm(), 0.0, 1e-9);
  }
  ASSERT_GT(com.y(), y_right);
  ASSERT_LT(com.y(), y_left);
  const double outside = com.x() - x_toe;  // distance beyond the front edge
  std::printf("lean %.2f rad: CoM %.3f m beyond the toes (upright CoM x %.3f, toes %.3f)\n", a,
              outside, com_up.x(), x_toe);
  ASSERT_GT(outside, 0.12);

  // Frames [60, 150) leaning (3 s at 30 fps >= balance_min_s = 2 s), upright elsewhere; both
  // feet labelled in contact throughout. The static model tests the CoM projection.
  Sequence seq = *clean_;
  seq.robot.contacts = Eigen::MatrixXd::Ones(T(), 2);
  for (int t = 0; t < T(); ++t) SetFrame(&seq, t, t >= 60 && t < 150 ? lean : up);
  const std::vector<std::string> kStatic = Concat(kStandingRelax, {"balance_model=static"});
  const StageResult r = Run(seq, kStatic);
  ASSERT_EQ(r.decision, Decision::kDrop) << r.details;
  EXPECT_EQ(r.reason, "balance");
  EXPECT_NEAR(r.metrics.at("com_outside_max_m"), outside, 1e-9);
  EXPECT_NEAR(r.metrics.at("balance_outside_max_s"), 3.0, 1e-12);
  ExpectRanges(r.bad_frames, {{60, 150}});
  // A shorter lean (1 s), or a margin beyond the overshoot, keeps it.
  for (int t = 0; t < T(); ++t) SetFrame(&seq, t, t >= 60 && t < 90 ? lean : up);
  EXPECT_EQ(Run(seq, kStatic).decision, Decision::kKeep);
  for (int t = 0; t < T(); ++t) SetFrame(&seq, t, t >= 60 && t < 150 ? lean : up);
  EXPECT_EQ(
      Run(seq, Concat(kStatic, {"balance_margin_m=" + std::to_string(outside + 0.01)})).decision,
      Decision::kKeep);

  // The dynamic model (default): while the lean is held nothing accelerates, so the ZMP is the
  // CoM projection and the same frames are off balance; only the frames next to the two
  // instantaneous jumps (a 0.6 rad step in one frame) see the accelerations.
  const StageResult z = Run(seq, kStandingRelax);
  ASSERT_EQ(z.decision, Decision::kDrop) << z.details;
  EXPECT_EQ(z.reason, "balance");
  EXPECT_THAT(z.details, ::testing::HasSubstr("zero-moment point"));
  ASSERT_EQ(z.bad_frames.size(), 1u);
  EXPECT_LE(std::abs(z.bad_frames[0].begin - 60), 2);
  EXPECT_LE(std::abs(z.bad_frames[0].end - 150), 2);
  EXPECT_GE(z.metrics.at("zmp_margin_max_m"), outside - 1e-9);
}

// A robot standing on its feet while its arms swing fast: the CoM stays over the feet, but the
// momentum of the arms moves the ZMP. Cross-checked against the static model on the same motion
// and against the ZMP of filters/balance.h.
TEST_F(RobotAttributesTest, ZmpMarginIsReportedAndMatchesTheBalanceModule) {
  Sequence seq = *clean_;
  seq.robot.contacts = Eigen::MatrixXd::Ones(T(), 2);
  const Standing up = StandingG1(G1(), 0.0);
  const int j = Model().JointIndex("left_shoulder_pitch_joint");
  for (int t = 0; t < T(); ++t) {
    SetFrame(&seq, t, up);
    seq.robot.q(t, j) = 0.8 * std::sin(2 * M_PI * 2.0 * t / seq.robot.fps);
  }
  const StageResult r = Run(seq, kStandingRelax);
  const BalanceTrace trace = MeasureBalance(G1(), seq.robot, 0.0025);
  EXPECT_NEAR(r.metrics.at("zmp_margin_max_m"), trace.zmp_outside_max(), 1e-12);
  EXPECT_NEAR(r.metrics.at("com_outside_max_m"), trace.com_outside_max(), 1e-12);
  // The swing moves the ZMP by more than it moves the CoM projection.
  EXPECT_GT(r.metrics.at("zmp_margin_max_m"), r.metrics.at("com_outside_max_m") + 0.005);
}

TEST_F(RobotAttributesTest, FirstFailingCheckInOrderGivesTheReason) {
  // A limit violation and a self-collision at once: joint_limits comes first.
  Sequence seq = *clean_;
  const Eigen::VectorXd pose = HandInChest(Model());
  for (int t = 80; t < 100; ++t) seq.robot.q.row(t) = pose.transpose();
  const int j = Model().JointIndex("right_knee_joint");
  seq.robot.q(10, j) = Model().joint(j).lower - 0.2;
  const StageResult r = Run(seq, Concat(kNoReach, {"velocity_limit_scale=100"}));
  EXPECT_EQ(r.reason, "joint_limits");
  // Metrics of the later checks are there too.
  EXPECT_GT(r.metrics.at("self_collision_depth_max_m"), 0.05);
}

TEST(BalanceGeometryTest, HullAndSignedDistanceByHand) {
  // A 2 x 1 rectangle with interior, repeated and collinear points.
  const std::vector<Eigen::Vector2d> hull =
      retarget::ConvexHull({{0, 0}, {2, 0}, {2, 1}, {0, 1}, {1, 0.5}, {1, 0}, {2, 1}, {0.5, 0.2}});
  ASSERT_EQ(hull.size(), 4u);
  double area = 0;  // shoelace: counter-clockwise gives +2
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& p = hull[i];
    const Eigen::Vector2d& q = hull[(i + 1) % hull.size()];
    area += 0.5 * (p.x() * q.y() - q.x() * p.y());
  }
  EXPECT_NEAR(area, 2.0, 1e-15);
  EXPECT_NEAR(retarget::SignedDistanceToConvexPolygon(hull, {1, 0.5}), -0.5, 1e-15);  // centre
  EXPECT_NEAR(retarget::SignedDistanceToConvexPolygon(hull, {1.8, 0.5}), -0.2,
              1e-15);  // near x = 2
  EXPECT_NEAR(retarget::SignedDistanceToConvexPolygon(hull, {3, 0.5}), 1.0,
              1e-15);                                                              // beyond an edge
  EXPECT_NEAR(retarget::SignedDistanceToConvexPolygon(hull, {5, 5}), 5.0, 1e-15);  // corner: 3-4-5
  EXPECT_NEAR(retarget::SignedDistanceToConvexPolygon(hull, {2, 0.3}), 0.0,
              1e-15);  // on the boundary
  // Degenerate hulls: a segment and a point.
  const std::vector<Eigen::Vector2d> seg = retarget::ConvexHull({{0, 0}, {1, 0}, {2, 0}});
  ASSERT_EQ(seg.size(), 2u);
  EXPECT_NEAR(retarget::SignedDistanceToConvexPolygon(seg, {1, 1}), 1.0, 1e-15);
  EXPECT_NEAR(
      retarget::SignedDistanceToConvexPolygon(retarget::ConvexHull({{1, 1}, {1, 1}}), {4, 5}), 5.0,
      1e-15);
  EXPECT_THROW(retarget::SignedDistanceToConvexPolygon({}, {0, 0}), Error);
}

}  // namespace
}  // namespace ikeer::filters
