// The upper-body motion signal and its energy E_m (method.md, metrics.md), in one place so that
// ikeer_refine (ncc_before / ncc_after) and retarget_metrics (ncc_robot) report the quantity the
// energy_envelope loss optimises:
//   m(t)  = the positions of the tracked points (a link origin or a robot.yaml point each) of
//           the keypoint map's `metrics.energy` keypoints relative to the pelvis
//           (p_W − p_WR, world axes), stacked: (T, 3 K);
//   E_m   = MotionEnergy(m, fps) (energy_ncc.h; the loss uses the interior frames only);
//   NCC   = Ncc(E_m, E_a).
// The signal is pelvis-relative, so the root's translation (sway, and any shake the
// refinement adds) is not motion energy: E_m measures gestures. The energy_envelope loss
// takes the same keypoints (its `keypoints` parameter, empty by default) and the same frame.
//
//   const MetricPointSets& sets = map.metrics();   // or the job's RetargetSetup::metrics()
//   const double ncc = UpperBodyEnergyNcc(robot.model, map, sets, trajectory, seq.audio_energy);
#pragma once

#include <Eigen/Core>

#include "retarget/metrics/metric_point_sets.h"
#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::retarget {

// m(t) along `trajectory` (FK of each frame with R_WR = trajectory.R_WR[t] as stored).
Eigen::MatrixXd UpperBodySignal(const RobotModel& model, const KeypointMap& map,
                                const MetricPointSets& sets, const RobotTrajectory& trajectory);

// NCC(E_m, E_a) against the audio energy on the same frames; NaN when there is nothing to
// correlate (fewer than 3 frames, E_a of another length).
double UpperBodyEnergyNcc(const RobotModel& model, const KeypointMap& map,
                          const MetricPointSets& sets, const RobotTrajectory& trajectory,
                          const Eigen::VectorXd& energy_a);

// The same from the trajectory's FK (`fk` of `trajectory`; the sequence's cache), which
// normalises the root quaternion first (trajectory_fk.h).
Eigen::MatrixXd UpperBodySignal(const TrajectoryFk& fk, const KeypointMap& map,
                                const MetricPointSets& sets, const RobotTrajectory& trajectory);
double UpperBodyEnergyNcc(const TrajectoryFk& fk, const KeypointMap& map,
                          const MetricPointSets& sets, const RobotTrajectory& trajectory,
                          const Eigen::VectorXd& energy_a);

}  // namespace ikeer::retarget
