#include "retarget/stages/retarget_metrics_stage.h"

#include <cmath>
#include <limits>

#include "curation/core/products.h"
#include "filters/feasibility_metrics.h"
#include "retarget/ground_contact.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/align_bc.h"
#include "retarget/metrics/energy_ncc.h"
#include "retarget/metrics/motion_metrics.h"
#include "retarget/metrics/trajectory_points.h"
#include "retarget/metrics/upper_body_energy.h"
#include "retarget/retarget_setup.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::retarget {
namespace {

using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;

constexpr char kStageName[] = "retarget_metrics";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class RetargetMetricsStage : public curation::Stage {
 public:
  RetargetMetricsStage(const Params& p, const curation::JobResources& r)
      : robot_(r.robot.get()),
        mode_(ParseBeatMode(p.GetString("align_mode"))),
        skating_threshold_(p.GetDouble("skating_height_m")) {
    if (robot_ == nullptr) throw Error(std::string(kStageName) + ": the job has no robot");
    if (r.retarget == nullptr) throw Error(std::string(kStageName) + ": the job has no retarget");
    setup_ = r.retarget;
    map_ = &setup_->map;
    // The point sets of the robot's keypoint map (metric_point_sets.h), loaded with the job.
    sets_ = &setup_->metrics();
    mpjpe_keypoints_ = sets_->g_mpjpe;
    for (const AlignPoint& a : sets_->align) human_upper_.push_back(a.human_joint);
    for (size_t f = 0; f < robot_->feet.size() && f < 2; ++f) {
      foot_points_.push_back(robot_->feet[f].toe);
      foot_points_.push_back(robot_->feet[f].heel);
      foot_side_.push_back(static_cast<int>(f));
      foot_side_.push_back(static_cast<int>(f));
    }
    if (!robot_->collision_path.empty()) {
      collision_ = std::make_unique<retarget::CollisionModel>(
          retarget::CollisionModel::Load(robot_->collision_path, robot_->model));
    }
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.human) return StageResult::Fail("no_human", "retarget_metrics needs human_fk");
    if (!seq.retarget) {
      return StageResult::Fail("no_targets", "retarget_metrics needs the retarget inputs");
    }
    if (seq.robot.empty()) {
      return StageResult::Fail("no_robot", "retarget_metrics needs a retargeting stage first");
    }
    const HumanKeypoints& human = *seq.human;
    const RobotTrajectory& traj = seq.robot;
    const RobotModel& model = robot_->model;
    const int T = traj.frames();
    const double fps = traj.fps;

    // The targets the trajectory was solved for (a trimmed piece's are the whole sequence's).
    const RetargetTargets& targets = seq.retarget->targets;
    const FootContacts& contacts = seq.retarget->contacts;
    const HumanScaling& scaling = seq.retarget->scaling;

    Eigen::MatrixXd effectors(T, 3 * sets_->jerk.size());
    Eigen::MatrixXd upper_rel(T, 3 * sets_->align.size());
    // The trajectory's FK, shared with every other stage that reads it (one pass).
    const TrajectoryFk& fk = seq.RobotFk(model);
    for (int t = 0; t < T; ++t) {
      const RobotData<double>& data = fk.frame(t);
      const Eigen::Vector3d p_WR = traj.p_WR.row(t).transpose();
      for (size_t i = 0; i < sets_->jerk.size(); ++i) {
        const Keypoint& kp = map_->keypoint(sets_->jerk[i]);
        effectors.block<1, 3>(t, 3 * i) = TransformPoint(data.X_WB[kp.body], kp.p_BP).transpose();
      }
      for (size_t i = 0; i < sets_->align.size(); ++i) {
        const AlignPoint& a = sets_->align[i];
        const Eigen::Vector3d p = TransformPoint(data.X_WB[a.body], a.p_BP);
        upper_rel.block<1, 3>(t, 3 * i) = (p - p_WR).transpose();
      }
    }

    Metrics m;
    // G_MPJPE and the feet: the functions robot_attributes thresholds (trajectory_points.h).
    m["g_mpjpe_m"] = TrajectoryGlobalMpjpe(fk, *map_, mpjpe_keypoints_, targets);
    const Eigen::MatrixXd feet = NamedPointTracks(fk, foot_points_);
    Eigen::VectorXd lower(model.num_q()), upper(model.num_q());
    for (int j = 0; j < model.num_q(); ++j) {
      lower(j) = model.joint(j).lower;
      upper(j) = model.joint(j).upper;
    }
    const JointViolation v = JointLimitViolation(traj.q, lower, upper);
    m["joint_violation_max_rad"] = v.max_rad;
    m["joint_violation_mean_rad"] = v.mean_rad;
    m["joint_violation_frames"] = v.frame_fraction;
    const Eigen::MatrixXd& human_contacts =
        traj.contacts.rows() == T ? traj.contacts : contacts.contacts;
    m["foot_contact_m"] = FootContactDistance(feet, foot_side_, human_contacts, 0.0);
    m["skating_mps"] = SkatingVelocity(feet, fps, 0.0, skating_threshold_);
    m["jerk_mps3"] = Jerk(effectors, fps);
    // OmniRetarget / holosoma feasibility figures and the worst ZMP margin.
    filters::AddFeasibilityMetrics(*robot_, collision_.get(), traj, fk, human_contacts, &m);
    // L1 diversity of this sequence, S / T (metrics.md; the corpus value is Σ S / Σ T), over the
    // pelvis-relative positions of the upper-body links, and of the same human joints.
    m["l1_diversity_robot"] = T > 0 ? L1DiversitySum(upper_rel) / T : kNaN;
    {
      Eigen::MatrixXd h(T, 3 * human_upper_.size());
      for (int t = 0; t < T; ++t) {
        for (size_t i = 0; i < human_upper_.size(); ++i) {
          h.block<1, 3>(t, 3 * i) =
              (human.position(t, human_upper_[i]) - human.position(t, 0)).transpose();
        }
      }
      m["l1_diversity_human"] = T > 0 ? L1DiversitySum(h) / T : kNaN;
    }

    if (seq.has_audio && seq.audio_energy.size() == T) {
      Eigen::MatrixXd human_upper_rel(T, 3 * human_upper_.size());
      Eigen::VectorXd human_speed(human_upper_.size());
      // The human joints the energy keypoints track, pelvis-relative like the robot's E_m
      // (upper_body_energy.h): ncc_human is the like-for-like NCC, not one the root sway
      // moves.
      Eigen::MatrixXd human_energy_rel(T, 3 * static_cast<Eigen::Index>(sets_->energy.size()));
      for (int t = 0; t < T; ++t) {
        const Eigen::Vector3d& p_WP = human.position(t, 0);
        for (size_t i = 0; i < human_upper_.size(); ++i) {
          human_upper_rel.block<1, 3>(t, 3 * i) =
              (human.position(t, human_upper_[i]) - p_WP).transpose();
        }
        for (size_t i = 0; i < sets_->energy.size(); ++i) {
          const int j = map_->keypoint(sets_->energy[i]).human_joint;
          human_energy_rel.block<1, 3>(t, 3 * static_cast<Eigen::Index>(i)) =
              (human.position(t, j) - p_WP).transpose();
        }
      }
      for (size_t i = 0; i < human_upper_.size(); ++i) {
        human_speed(i) = kBeat2MeanJointSpeed[human_upper_[i]];
      }
      // The same joints as the robot links: the like-for-like comparison.
      m["align_human_links"] =
          AlignSequence(human_upper_rel, human_speed, fps, seq.audio, mode_).bc;
      // The upper-body energy the refinement optimises and reports (upper_body_energy.h).
      m["ncc_robot"] = UpperBodyEnergyNcc(fk, *map_, *sets_, traj, seq.audio_energy);
      m["ncc_human"] = EnergyNcc(human_energy_rel, fps, seq.audio_energy);
      m["align_human"] = HumanAlign(human, seq.audio, mode_).bc;
      const std::vector<AlignPoint>& align = sets_->align;
      Eigen::VectorXd mean_speed(align.size());
      for (size_t i = 0; i < align.size(); ++i) {
        double scale = scaling.root_scale;
        for (const auto& c : scaling.chains) {
          if (c.name == align[i].chain) scale = c.scale;
        }
        mean_speed(i) = kBeat2MeanJointSpeed[align[i].human_joint] * scale;
      }
      m["align_robot"] = AlignSequence(upper_rel, mean_speed, fps, seq.audio, mode_).bc;
    } else {
      m["ncc_robot"] = m["ncc_human"] = m["align_human"] = m["align_robot"] = kNaN;
      m["align_human_links"] = kNaN;
    }
    return StageResult::Keep(std::move(m));
  }

 private:
  const RobotDescription* robot_;
  const BeatMode mode_;
  const double skating_threshold_;
  std::shared_ptr<const RetargetSetup> setup_;
  const KeypointMap* map_ = nullptr;       // setup_->map
  const MetricPointSets* sets_ = nullptr;  // the map's metric point sets (the job's setup)
  std::unique_ptr<retarget::CollisionModel> collision_;  // null: the robot declares no capsules
  std::vector<int> mpjpe_keypoints_, human_upper_, foot_points_, foot_side_;
};

}  // namespace

curation::StageInfo RetargetMetricsStageInfo() {
  curation::ParamDecls d;
  d.Moved("keypoint_map", "moved to the job's `retarget.keypoint_map`")
      .String("align_mode", "paper", "Align/BC: the code of record's quirk, or corrected",
              {"paper", "corrected"})
      .Double("skating_height_m", 0.0025, 1e-5, 0.1,
              "a foot point is on the ground below this height (PHUMA: 2.5 mm)");
  curation::StageInfo info{
      kStageName,
      "measure retargeting quality (G_MPJPE, limits, contact, skating, jerk, NCC, Align)",
      std::move(d),
      [](const Params& p, const curation::JobResources& r) {
        return std::make_unique<RetargetMetricsStage>(p, r);
      },
      {"human_fk"}};
  info.needs_products = {curation::kProductHuman, curation::kProductRetarget,
                         curation::kProductTrajectory};
  return info;
}

}  // namespace ikeer::retarget
