#include "filters/robot_attributes_stage.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "curation/core/products.h"
#include "filters/robot_checks/balance_check.h"
#include "filters/robot_checks/joint_limit_check.h"
#include "filters/robot_checks/joint_velocity_check.h"
#include "filters/robot_checks/pose_error_check.h"
#include "filters/robot_checks/reach_check.h"
#include "filters/robot_checks/robot_check.h"
#include "filters/robot_checks/self_collision_check.h"
#include "filters/robot_checks/skating_check.h"
#include "io/error.h"
#include "retarget/retarget_setup.h"
#include "retarget/robot_description.h"

namespace ikeer::filters {
namespace {

using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;

constexpr char kStageName[] = "robot_attributes";

class RobotAttributesStage : public curation::Stage {
 public:
  RobotAttributesStage(const Params& p, const curation::JobResources& r) : robot_(r.robot.get()) {
    if (robot_ == nullptr) throw Error(std::string(kStageName) + ": the job has no robot");
    if (r.retarget == nullptr) {
      throw Error(std::string(kStageName) + ": the job has no retarget set-up");
    }
    // The checks, in the order they judge (the first that fails names the drop).
    checks_.push_back(std::make_unique<JointLimitCheck>(p));
    checks_.push_back(std::make_unique<JointVelocityCheck>(p));
    checks_.push_back(std::make_unique<SelfCollisionCheck>(p, *robot_));
    checks_.push_back(std::make_unique<ReachCheck>(p, r));
    checks_.push_back(std::make_unique<PoseErrorCheck>(p, r));
    checks_.push_back(std::make_unique<SkatingCheck>(p, *robot_));
    checks_.push_back(std::make_unique<BalanceCheck>(p));
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.retarget) {
      return StageResult::Fail("no_targets", "robot_attributes needs the retarget inputs");
    }
    if (seq.robot.empty()) {
      return StageResult::Fail("no_robot", "robot_attributes needs a retargeting stage first");
    }
    const retarget::RobotTrajectory& traj = seq.robot;
    const int T = traj.frames();
    const int N = robot_->model.num_q();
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

    // Every check measures (the report carries all figures); the first failure decides.
    const RobotCheckInput in{*robot_, traj, seq.RobotFk(robot_->model), targets};
    Metrics m;
    std::optional<CheckDrop> drop;
    for (const std::unique_ptr<RobotCheck>& check : checks_) {
      std::optional<CheckDrop> d = check->Run(in, &m);
      if (d && !drop) drop = std::move(d);
    }
    if (!drop) return StageResult::Keep(std::move(m));
    return StageResult::Drop(std::move(drop->reason), std::move(drop->details), std::move(m))
        .WithBadFrames(std::move(drop->bad_frames));
  }

 private:
  const retarget::RobotDescription* robot_;
  std::vector<std::unique_ptr<RobotCheck>> checks_;
};

}  // namespace

curation::StageInfo RobotAttributesStageInfo() {
  curation::ParamDecls d;
  d.Moved("keypoint_map", "moved to the job's `retarget.keypoint_map`");
  JointLimitCheck::Declare(&d);
  JointVelocityCheck::Declare(&d);
  SelfCollisionCheck::Declare(&d);
  ReachCheck::Declare(&d);
  PoseErrorCheck::Declare(&d);
  SkatingCheck::Declare(&d);
  BalanceCheck::Declare(&d);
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
