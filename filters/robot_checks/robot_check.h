// One of the robot_attributes filter's checks (joint limits, joint speed, self-collision, reach,
// pose error, skating, balance): a unit with its own declared parameters, what it measures and
// its verdict. The stage (filters/robot_attributes_stage.h) builds them in a fixed order, runs
// every one so the report carries all their figures, and drops the motion at the first check
// that fails.
//
// Every check measures the same input: the final trajectory, its FK (the sequence's cache, one
// pass for all checks and retarget_metrics; retarget/trajectory_fk.h) and the targets the
// trajectory was solved for (a trimmed piece's are the whole sequence's).
//
//   class JointLimitCheck : public RobotCheck {
//    public:
//     static void Declare(curation::ParamDecls* d);            // its parameters
//     JointLimitCheck(const curation::Params& p, const curation::JobResources& r);
//     std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const override;
//   };
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "curation/core/sequence.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/robot_trajectory.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::filters {

// What every check reads (T frames throughout; the stage checks the sizes first).
struct RobotCheckInput {
  const retarget::RobotDescription& robot;
  const retarget::RobotTrajectory& traj;
  const retarget::TrajectoryFk& fk;          // FK of traj on robot.model
  const retarget::RetargetTargets& targets;  // what traj was solved for
  int frames() const { return traj.frames(); }
};

// A failed check: the report's reason code and details, and the frames at fault (empty = the
// whole motion; the trim policy cuts at them otherwise).
struct CheckDrop {
  std::string reason;
  std::string details;
  std::vector<curation::FrameRange> bad_frames;
};

class RobotCheck {
 public:
  virtual ~RobotCheck() = default;
  // Adds this check's figures to *m; returns the drop when the motion fails the check. Const:
  // a check keeps no per-sequence state (the stage instance is per worker anyway).
  virtual std::optional<CheckDrop> Run(const RobotCheckInput& in, curation::Metrics* m) const = 0;
};

}  // namespace ikeer::filters
