// The per-sequence products: `retarget_targets` makes the retarget inputs once, and every stage
// after it reads that one product — on the whole sequence and on a trimmed piece — instead of
// rebuilding its own targets. Oracles: the robot's own forward kinematics (targets replaced by
// the trajectory's FK give zero pose error in both measuring stages), a rigid shift of every
// target (the per-frame IK follows it exactly), and the untouched whole-sequence values for a
// piece. The job loader refuses a graph whose needs nothing makes, before any work.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "common/run_fixture.h"
#include "common/stage_harness.h"
#include "common/test_util.h"
#include "curation/builtins/builtin_stages.h"
#include "curation/core/sequence.h"
#include "curation/job_config.h"
#include "curation/open_job.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/retarget_setup.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"

namespace ikeer {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::Sequence;
using ::testing::HasSubstr;

class ProductsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    harness_ = new testing::StageHarness();
    seq_ = new Sequence(harness_->CleanSequence(
        testing::DemoCorpus(3, 10, 31), {"load", "human_fk", "retarget_targets", "ik_init"}));
  }
  static void TearDownTestSuite() {
    delete seq_;
    delete harness_;
  }

  // `seq` with every keypoint target replaced by where its robot point is under the trajectory.
  static Sequence TargetsFromOwnFk(Sequence seq) {
    const retarget::RobotDescription& robot = *harness_->resources().robot;
    const retarget::KeypointMap& map = harness_->resources().retarget->map;
    retarget::RobotData<double> data(robot.model);
    retarget::RetargetTargets& targets = seq.retarget->targets;
    for (int t = 0; t < targets.frames(); ++t) {
      const Eigen::Vector3d p_WR = seq.robot.p_WR.row(t).transpose();
      const Eigen::Matrix3d R_WR = seq.robot.R_WR[t].normalized().toRotationMatrix();
      const Eigen::VectorXd q = seq.robot.q.row(t).transpose();
      retarget::ForwardKinematics(robot.model, p_WR, R_WR, q, &data);
      for (int k = 0; k < map.num_keypoints(); ++k) {
        const retarget::Keypoint& kp = map.keypoint(k);
        targets.mutable_position(t, k) = data.X_WB[kp.body] * kp.p_BP;
      }
    }
    return seq;
  }

  static testing::StageHarness* harness_;
  static Sequence* seq_;
};

testing::StageHarness* ProductsTest::harness_ = nullptr;
Sequence* ProductsTest::seq_ = nullptr;

TEST_F(ProductsTest, TheMeasuringStagesReadTheSequencesTargets) {
  ASSERT_TRUE(seq_->retarget.has_value());
  const Sequence own = TargetsFromOwnFk(*seq_);
  const curation::Metrics before = harness_->Measure(*seq_);
  // ik_init does not reach its targets exactly (4.3 mm since the calibrated targets agree with
  // the rotation targets; it was above 5 mm before).
  EXPECT_GT(before.at("g_mpjpe_m"), 0.002);
  const curation::Metrics after = harness_->Measure(own);
  EXPECT_LT(after.at("g_mpjpe_m"), 1e-9);
  // robot_attributes thresholds the same pose error on the same product.
  Sequence copy = own;
  const curation::StageResult r =
      harness_->Make("robot_attributes", {"reach_samples=2000"})->Process(copy);
  ASSERT_TRUE(r.metrics.count("g_mpjpe_m")) << r.details;
  EXPECT_LT(r.metrics.at("g_mpjpe_m"), 1e-9);
}

// The trajectory's FK is made once, by the first stage that reads it, and shared: after
// robot_attributes and retarget_metrics the record holds the one cache object; changing the
// trajectory makes RobotFk compute a new one, and a trimmed piece carries its slice.
TEST_F(ProductsTest, TheTrajectoryFkIsMadeOnceAndDroppedWhenTheTrajectoryChanges) {
  const retarget::RobotModel& model = harness_->resources().robot->model;
  Sequence seq = *seq_;
  seq.robot_fk.reset();
  ASSERT_EQ(harness_->Make("robot_attributes", {"reach_keypoints=[]"})->Process(seq).decision,
            Decision::kKeep);
  ASSERT_NE(seq.robot_fk, nullptr);
  const retarget::TrajectoryFk* first = seq.robot_fk.get();
  ASSERT_EQ(harness_->Make("retarget_metrics")->Process(seq).decision, Decision::kKeep);
  EXPECT_EQ(seq.robot_fk.get(), first);
  EXPECT_EQ(&seq.RobotFk(model), first);

  const Sequence piece = curation::SliceSequence(seq, {40, 90});
  ASSERT_NE(piece.robot_fk, nullptr);
  EXPECT_TRUE(piece.robot_fk->Matches(model, piece.robot));
  EXPECT_EQ(piece.robot_fk->frame(0).X_WB[3].p, first->frame(40).X_WB[3].p);

  seq.robot.q(7, 2) += 0.1;  // a stage changed the trajectory
  const std::shared_ptr<const retarget::TrajectoryFk> stale = seq.robot_fk;
  const retarget::TrajectoryFk& fresh = seq.RobotFk(model);
  EXPECT_NE(&fresh, stale.get());
  EXPECT_TRUE(fresh.Matches(model, seq.robot));
  EXPECT_FALSE(stale->Matches(model, seq.robot));
  retarget::RobotData<double> data(model);
  retarget::ForwardKinematics(model, Eigen::Vector3d(seq.robot.p_WR.row(7).transpose()),
                              seq.robot.R_WR[7].normalized().toRotationMatrix(),
                              Eigen::VectorXd(seq.robot.q.row(7).transpose()), &data);
  for (int b = 0; b < model.num_bodies(); ++b) EXPECT_EQ(fresh.frame(7).X_WB[b].p, data.X_WB[b].p);
}

TEST_F(ProductsTest, IkInitTracksTheProductNotItsOwnTargets) {
  Sequence shifted = *seq_;
  const Eigen::Vector3d d(0.10, -0.05, 0.0);
  retarget::RetargetTargets& targets = shifted.retarget->targets;
  for (int t = 0; t < targets.frames(); ++t) {
    for (int k = 0; k < targets.num_keypoints(); ++k) targets.mutable_position(t, k) += d;
  }
  ASSERT_EQ(harness_->Make("ik_init")->Process(shifted).decision, Decision::kKeep);
  // A rigid shift of every target moves the free-floating root by exactly that shift (the joints
  // see the same relative targets); the solver's tolerance is well under a millimetre.
  double worst = 0.0;
  for (int t = 0; t < shifted.robot.frames(); ++t) {
    const Eigen::Vector3d moved = (shifted.robot.p_WR.row(t) - seq_->robot.p_WR.row(t)).transpose();
    worst = std::max(worst, (moved - d).norm());
  }
  EXPECT_LT(worst, 1e-3);
}

TEST_F(ProductsTest, ATrimmedPieceKeepsTheWholeSequencesTargetsAndGround) {
  const int b = 60, e = 200;
  const Sequence piece = curation::SliceSequence(*seq_, {b, e});
  ASSERT_TRUE(piece.retarget.has_value());
  const retarget::RetargetInputs& whole = *seq_->retarget;
  const retarget::RetargetInputs& part = *piece.retarget;
  ASSERT_EQ(part.targets.frames(), e - b);
  ASSERT_EQ(part.contacts.contacts.rows(), e - b);
  EXPECT_EQ(part.targets.ground_shift_z, whole.targets.ground_shift_z);
  EXPECT_EQ(part.contacts.ground_z, whole.contacts.ground_z);
  EXPECT_EQ(part.scaling.root_scale, whole.scaling.root_scale);
  for (int t = 0; t < e - b; ++t) {
    EXPECT_EQ(part.contacts.contacts.row(t), whole.contacts.contacts.row(b + t)) << t;
    EXPECT_EQ(part.targets.root_rotation(t), whole.targets.root_rotation(b + t)) << t;
    for (int k = 0; k < part.targets.num_keypoints(); ++k) {
      ASSERT_EQ(part.targets.position(t, k), whole.targets.position(b + t, k)) << t << " " << k;
      ASSERT_EQ(part.targets.rotation(t, k), whole.targets.rotation(b + t, k)) << t << " " << k;
    }
  }
  // The piece's metrics are measured against those targets: its robot trajectory is the slice
  // of the whole one, so the FK-target trick gives zero error on the piece too.
  const Sequence own_piece = curation::SliceSequence(TargetsFromOwnFk(*seq_), {b, e});
  EXPECT_LT(harness_->Measure(own_piece).at("g_mpjpe_m"), 1e-9);
}

TEST_F(ProductsTest, RetargetTargetsReportsGroundContactsAndScales) {
  Sequence seq = *seq_;
  seq.retarget.reset();
  const curation::StageResult r = harness_->Make("retarget_targets")->Process(seq);
  ASSERT_EQ(r.decision, Decision::kKeep) << r.details;
  ASSERT_TRUE(seq.retarget.has_value());
  for (const char* key :
       {"ground_z_m", "ground_shift_m", "ground_from_contacts", "contact_frac_left",
        "contact_frac_right", "scale_root", "scale_left_leg", "scale_right_arm"}) {
    EXPECT_EQ(r.metrics.count(key), 1u) << key;
  }
  EXPECT_EQ(r.metrics.at("ground_from_contacts"), 1.0);  // the demo speaker stands
  EXPECT_GT(r.metrics.at("scale_root"), 0.7);  // G1 legs are ~80 % of the neutral SMPL-X's
  EXPECT_LT(r.metrics.at("scale_root"), 0.9);
  // The same values the first run made (deterministic, one function).
  EXPECT_EQ(seq.retarget->targets.ground_shift_z, seq_->retarget->targets.ground_shift_z);
  // Without the human joint frames it fails with the stage to add.
  Sequence bare;
  const curation::StageResult f = harness_->Make("retarget_targets")->Process(bare);
  EXPECT_EQ(f.decision, Decision::kFail);
  EXPECT_THAT(f.details, HasSubstr("human_fk"));
}

// A job whose ik_init needs the retarget inputs but has no stage that makes them, and a stage
// parameter that moved to the job's retarget section: both refused before any work, with the
// key and what to do.
// The keypoint map's metric point sets are read once, with the map, into the job's
// RetargetSetup: after OpenJob the map file is gone, and every stage that measures over them
// (ikeer_refine and its energy-envelope loss, robot_attributes, retarget_metrics) is still made
// from the job's resources. The sets are the file's, as an independent parse of it gives them.
TEST(ProductGraphTest, TheMetricPointSetsAreLoadedOnceWithTheJob) {
  testing::ScratchDir dir("products-metrics");
  const fs::path map_file = dir / "map.yaml";
  fs::copy_file(testing::SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", map_file);
  testing::WriteTextFile(
      dir / "job.yaml",
      "corpus: {path: " + testing::DemoCorpus(3, 10, 31).string() + "}\nrobot: " +
          (testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() +
          "\nretarget: {keypoint_map: " + map_file.string() +
          "}\nstages:\n  - stage: load\n  - stage: human_fk\n  - stage: retarget_targets\n"
          "  - stage: ik_init\n  - stage: ikeer_refine\n  - stage: robot_attributes\n"
          "    params: {reach_keypoints: []}\n  - stage: retarget_metrics\n");
  curation::OpenJobOptions options;
  options.config_file = (dir / "job.yaml").string();
  const curation::OpenedJob job = curation::OpenJob(curation::BuiltinRegistries(), options);
  const retarget::RetargetSetup& setup = *job.resources.retarget;
  const retarget::KeypointMap& map = setup.map;
  const YAML::Node file = YAML::LoadFile(map_file.string());
  const retarget::MetricPointSets parsed =
      retarget::ParseMetricPointSets(file["metrics"], map, *job.resources.robot);
  EXPECT_EQ(&setup.metrics(), &map.metrics());  // one copy, the map's
  EXPECT_EQ(setup.metrics().g_mpjpe, parsed.g_mpjpe);
  EXPECT_EQ(setup.metrics().jerk, parsed.jerk);
  EXPECT_EQ(setup.metrics().energy, parsed.energy);
  ASSERT_EQ(setup.metrics().align.size(), parsed.align.size());
  for (size_t i = 0; i < parsed.align.size(); ++i) {
    EXPECT_EQ(setup.metrics().align[i].link, parsed.align[i].link);
    EXPECT_EQ(setup.metrics().align[i].body, parsed.align[i].body);
    EXPECT_EQ(setup.metrics().align[i].chain, parsed.align[i].chain);
  }
  EXPECT_EQ(map.keypoint(setup.metrics().g_mpjpe.front()).name, "left_hip");

  fs::remove(map_file);
  for (const curation::StageConfig& s : job.config.stages) {
    if (s.stage == "load") continue;
    SCOPED_TRACE(s.stage);
    EXPECT_NO_THROW(job.stages.Find(s.stage)->create(s.params, job.resources));
  }
}

TEST(ProductGraphTest, NeedsNothingMakesAndMovedKeysAreConfigErrors) {
  testing::ScratchDir dir("products-graph");
  const curation::StageRegistry registry = curation::BuiltinRegistries().stages;
  const std::string head =
      "corpus: {path: " + (dir / "corpus").string() + "}\nrobot: " +
      (testing::SourceDir() / "configs/robots/unitree_g1_29dof/robot.yaml").string() +
      "\nstages:\n  - stage: load\n  - stage: human_fk\n";
  testing::WriteTextFile(dir / "missing.yaml",
                         head + "  - stage: ik_init\n    needs: [human_fk]\n");
  try {
    curation::LoadJobConfig((dir / "missing.yaml").string(), {}, registry);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const curation::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("stages (ik_init)"));
    EXPECT_THAT(e.what(), HasSubstr("needs the product 'retarget'"));
    EXPECT_THAT(e.what(), HasSubstr("add one of: retarget_targets"));
  }
  // Made, but only after it is needed: the order decides, not the list.
  testing::WriteTextFile(dir / "late.yaml",
                         head +
                             "  - stage: ik_init\n    needs: [human_fk]\n"
                             "  - stage: retarget_targets\n    needs: [ik_init]\n");
  EXPECT_THROW(curation::LoadJobConfig((dir / "late.yaml").string(), {}, registry),
               curation::ConfigError);
  testing::WriteTextFile(dir / "ok.yaml",
                         head + "  - stage: retarget_targets\n  - stage: ik_init\n");
  EXPECT_NO_THROW(curation::LoadJobConfig((dir / "ok.yaml").string(), {}, registry));

  testing::WriteTextFile(
      dir / "moved.yaml",
      head +
          "  - stage: retarget_targets\n  - stage: ik_init\n    params: {keypoint_map: m.yaml}\n");
  try {
    curation::LoadJobConfig((dir / "moved.yaml").string(), {}, registry);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const curation::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("stages[3] (ik_init).params.keypoint_map"));
    EXPECT_THAT(e.what(), HasSubstr("retarget.keypoint_map"));
  }
  testing::WriteTextFile(dir / "badmap.yaml", head + "  - stage: retarget_targets\n" +
                                                  "retarget: {keypoint_map: nowhere.yaml}\n");
  try {
    curation::LoadJobConfig((dir / "badmap.yaml").string(), {}, registry);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const curation::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("retarget.keypoint_map"));
    EXPECT_THAT(e.what(), HasSubstr("nowhere.yaml"));
  }
  // The default map: in the job's folder if it has one, else beside the robot's configs; a
  // relative path resolves against the job's folder.
  const curation::JobConfig def = curation::LoadJobConfig((dir / "ok.yaml").string(), {}, registry);
  EXPECT_EQ(def.retarget.keypoint_map,
            (testing::SourceDir() / "configs/keypoint_maps/g1_smplx.yaml").lexically_normal());
  testing::WriteTextFile(
      dir / "my_map.yaml",
      testing::ReadTextFile(testing::SourceDir() / "configs/keypoint_maps/g1_smplx.yaml"));
  const curation::JobConfig mine = curation::LoadJobConfig(
      (dir / "ok.yaml").string(), {"retarget.keypoint_map=" + (dir / "my_map.yaml").string()},
      registry);
  EXPECT_EQ(mine.retarget.keypoint_map, (dir / "my_map.yaml").string());
  EXPECT_NE(def.Hash(), mine.Hash());  // the map is part of what decides the outputs
}

}  // namespace
}  // namespace ikeer
