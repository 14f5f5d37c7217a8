// The `retarget_metrics` stage on a demo sequence retargeted by ik_init, then on trajectories
// changed in known ways: each metric must move exactly as its definition says.
#include "retarget/stages/retarget_metrics_stage.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/run_fixture.h"
#include "common/stage_harness.h"
#include "curation/builtins/builtin_stages.h"
#include "io/beat2_corpus.h"
#include "retarget/robot_description.h"

namespace ikeer::retarget {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::Params;
using curation::Sequence;

class RetargetMetricsStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    seq_ = harness_.CleanSequence(testing::DemoCorpus(4, 8, 21),
                                  {"load", "human_fk", "retarget_targets", "ik_init"});
  }

  curation::Metrics Measure(Sequence seq) { return harness_.Measure(std::move(seq)); }

  testing::StageHarness harness_;
  Sequence seq_;
};

// The human's NCC is measured pelvis-relative, like the robot's E_m: swaying the whole human by
// 5 cm at 1.3 Hz (every joint moved alike) leaves ncc_human and the like-for-like Align exactly
// as they were (world-frame, the sway would be motion energy).
TEST_F(RetargetMetricsStageTest, HumanEnergyIgnoresTheRootsSway) {
  const curation::Metrics still = Measure(seq_);
  Sequence swayed = seq_;
  retarget::HumanKeypoints& h = *swayed.human;
  for (int t = 0; t < h.num_frames(); ++t) {
    const Eigen::Vector3d d(0.05 * std::sin(2 * M_PI * 1.3 * t / h.fps()), 0.0, 0.0);
    for (int j : h.joints()) h.mutable_position(t, j) += d;
  }
  const curation::Metrics moved = Measure(swayed);
  EXPECT_NEAR(moved.at("ncc_human"), still.at("ncc_human"), 1e-9);
  EXPECT_NEAR(moved.at("align_human_links"), still.at("align_human_links"), 1e-9);
}

TEST_F(RetargetMetricsStageTest, IkInitOutputIsWithinLimitsOnTheGroundAndTracking) {
  const curation::Metrics m = Measure(seq_);
  EXPECT_EQ(m.at("joint_violation_max_rad"), 0.0);
  EXPECT_EQ(m.at("joint_violation_frames"), 0.0);
  EXPECT_GT(m.at("g_mpjpe_m"), 0.0);
  EXPECT_LT(m.at("g_mpjpe_m"), 0.06);       // a few cm: structural G1/SMPL-X differences
  EXPECT_LT(m.at("foot_contact_m"), 0.01);  // soles placed on z = 0 while the human stands
  EXPECT_TRUE(std::isfinite(m.at("skating_mps")));
  EXPECT_LT(m.at("skating_mps"), 0.05);
  EXPECT_GT(m.at("jerk_mps3"), 0.0);
  // The demo's gestures follow its speech: the human's energy correlates with the audio, and
  // the retargeted motion keeps most of it.
  EXPECT_GT(m.at("ncc_human"), 0.1);
  EXPECT_GT(m.at("ncc_robot"), 0.1);
  // Diversity: positive, and the robot (scaled to G1 size, ~0.7-0.8 of the human) moves less.
  EXPECT_GT(m.at("l1_diversity_robot"), 0.0);
  EXPECT_LT(m.at("l1_diversity_robot"), m.at("l1_diversity_human"));
  for (const char* k : {"align_human", "align_robot", "align_human_links"}) {
    EXPECT_GE(m.at(k), 0.0) << k;
    EXPECT_LE(m.at(k), 1.0) << k;
  }
}

TEST_F(RetargetMetricsStageTest, JointViolationIsTheAmountBeyondTheUrdfLimit) {
  Sequence s = seq_;
  const auto& knee = harness_.resources().robot->model.joint(3);  // left_knee_joint
  s.robot.q(10, 3) = knee.upper + 0.1;
  s.robot.q(20, 3) = knee.lower - 0.05;
  const curation::Metrics m = Measure(s);
  EXPECT_NEAR(m.at("joint_violation_max_rad"), 0.1, 1e-12);
  EXPECT_NEAR(m.at("joint_violation_frames"), 2.0 / s.frames(), 1e-12);
}

TEST_F(RetargetMetricsStageTest, DiversityIsTheMeanAbsoluteDeviationOfTheLinks) {
  // A rigid translation of the whole robot changes no pelvis-relative position: same diversity;
  // a robot frozen in its first frame has none.
  Sequence moved = seq_, frozen = seq_;
  moved.robot.p_WR.col(0).array() += 1.0;
  for (int t = 0; t < frozen.frames(); ++t) {
    frozen.robot.q.row(t) = seq_.robot.q.row(0);
    frozen.robot.p_WR.row(t) = seq_.robot.p_WR.row(0);
    frozen.robot.R_WR[t] = seq_.robot.R_WR[0];
  }
  EXPECT_NEAR(Measure(moved).at("l1_diversity_robot"), Measure(seq_).at("l1_diversity_robot"),
              1e-9);
  EXPECT_NEAR(Measure(frozen).at("l1_diversity_robot"), 0.0, 1e-12);
}

TEST_F(RetargetMetricsStageTest, LiftedRobotNeverTouchesSoSkatingIsNaNNotZero) {
  Sequence s = seq_;
  s.robot.p_WR.col(2).array() += 0.5;
  const curation::Metrics m = Measure(s);
  EXPECT_TRUE(std::isnan(m.at("skating_mps")));
  EXPECT_GT(m.at("foot_contact_m"), 0.45);  // ~0.5 m above the ground while the human stands
}

TEST_F(RetargetMetricsStageTest, SlidingTheWholeRobotShowsAsSkatingAtThatSpeed) {
  Sequence a = seq_, b = seq_;
  const double v = 0.2;  // m/s along X
  for (int t = 0; t < b.frames(); ++t) b.robot.p_WR(t, 0) += v * t / b.fps();
  const double base = Measure(a).at("skating_mps");
  const double slid = Measure(b).at("skating_mps");
  // Rigidly translating every frame adds v to each foot point's horizontal velocity.
  EXPECT_NEAR(slid, v, base + 0.02);
  EXPECT_GT(slid, base + 0.15);
}

}  // namespace
}  // namespace ikeer::retarget
