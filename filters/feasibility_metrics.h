// The physical-feasibility metrics of a retargeted motion as OmniRetarget / holosoma report them
// (holosoma_retargeting `evaluation/eval_retargeting.py`; definitions and thresholds in
// retarget/metrics/motion_metrics.h), plus the worst ZMP margin of the dynamic balance check
// (filters/balance.h). The retarget_metrics stage writes them into every report; `ikeer eval`
// averages them per variant.
//
//   penetration_ground_frac, _depth_m, _max_m   the lowest point of the robot's capsules
//                                    (collision.yaml) below the floor z = 0: duration (fraction
//                                    of frames deeper than 1 cm), mean depth over those frames,
//                                    largest depth
//   penetration_self_frac, _depth_m, _max_m     the deepest interpenetrating capsule pair (the
//                                    collision model's checked pairs), the same three figures
//   sliding_frac                     foot-sliding duration: contact frames on which a contact
//                                    foot's toe moved > 1 cm since the previous frame
//   contact_preservation             contact frames on which every contact foot's lowest sole
//                                    point is within 2 cm of the floor
//   zmp_margin_max_m                 the largest distance of the ZMP outside the support polygon
//                                    of the contact feet (m; <= 0: always inside, by that much),
//                                    over the frames where a ZMP exists
//   zmp_double_support_margin_max_m  the same over the frames with both feet in contact (where
//                                    the refinement's zmp loss works)
//   zmp_double_support_outside_frac  the fraction of those frames with the ZMP outside
//   zmp_unloaded_frac                contact frames without a ZMP (the CoM falls at >= g: the
//                                    feet carry no load, a jump's take-off or landing), of all
// Contact labels: the trajectory's (the retargeting solved for them; robot.yaml feet "left" and
// "right" are columns 0 and 1). NaN where a figure is undefined (no contact frame, no
// collision model).
#pragma once

#include <Eigen/Core>

#include "curation/core/sequence.h"
#include "retarget/collision_model.h"
#include "retarget/robot_description.h"
#include "retarget/robot_trajectory.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::filters {

// Adds the metrics above to `m`. `fk` is the FK of `traj` on robot.model (the sequence's
// cache); `collision` may be null (the penetration figures are then NaN); `contacts` (T, 2) are
// the labels to use when traj.contacts is empty.
void AddFeasibilityMetrics(const retarget::RobotDescription& robot,
                           const retarget::CollisionModel* collision,
                           const retarget::RobotTrajectory& traj, const retarget::TrajectoryFk& fk,
                           const Eigen::MatrixXd& contacts, curation::Metrics* m);

}  // namespace ikeer::filters
