#include "retarget/metrics/upper_body_energy.h"

#include <limits>

#include "retarget/keypoint_map.h"
#include "retarget/metrics/energy_ncc.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {

Eigen::MatrixXd UpperBodySignal(const RobotModel& model, const KeypointMap& map,
                                const MetricPointSets& sets, const RobotTrajectory& trajectory) {
  const int T = trajectory.frames();
  Eigen::MatrixXd m(T, 3 * static_cast<int>(sets.energy.size()));
  RobotData<double> data(model);
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d p_WR = trajectory.p_WR.row(t).transpose();
    const Eigen::VectorXd q = trajectory.q.row(t).transpose();
    const Eigen::Matrix3d R_WR = trajectory.R_WR[static_cast<size_t>(t)].toRotationMatrix();
    ForwardKinematics(model, p_WR, R_WR, q, &data);
    for (size_t i = 0; i < sets.energy.size(); ++i) {
      const Keypoint& kp = map.keypoint(sets.energy[i]);
      m.block<1, 3>(t, 3 * static_cast<int>(i)) =
          (TransformPoint(data.X_WB[static_cast<size_t>(kp.body)], kp.p_BP) - p_WR).transpose();
    }
  }
  return m;
}

double UpperBodyEnergyNcc(const RobotModel& model, const KeypointMap& map,
                          const MetricPointSets& sets, const RobotTrajectory& trajectory,
                          const Eigen::VectorXd& energy_a) {
  const int T = trajectory.frames();
  if (energy_a.size() != T || T < 3 || sets.energy.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return EnergyNcc(UpperBodySignal(model, map, sets, trajectory), trajectory.fps, energy_a);
}

Eigen::MatrixXd UpperBodySignal(const TrajectoryFk& fk, const KeypointMap& map,
                                const MetricPointSets& sets, const RobotTrajectory& trajectory) {
  const int T = fk.frames();
  Eigen::MatrixXd m(T, 3 * static_cast<int>(sets.energy.size()));
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d p_WR = trajectory.p_WR.row(t).transpose();
    for (size_t i = 0; i < sets.energy.size(); ++i) {
      const Keypoint& kp = map.keypoint(sets.energy[i]);
      m.block<1, 3>(t, 3 * static_cast<int>(i)) =
          (fk.Point(t, kp.body, kp.p_BP) - p_WR).transpose();
    }
  }
  return m;
}

double UpperBodyEnergyNcc(const TrajectoryFk& fk, const KeypointMap& map,
                          const MetricPointSets& sets, const RobotTrajectory& trajectory,
                          const Eigen::VectorXd& energy_a) {
  const int T = fk.frames();
  if (energy_a.size() != T || T < 3 || sets.energy.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return EnergyNcc(UpperBodySignal(fk, map, sets, trajectory), trajectory.fps, energy_a);
}

}  // namespace ikeer::retarget
