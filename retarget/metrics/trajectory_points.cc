#include "retarget/metrics/trajectory_points.h"

#include <string>

#include "io/error.h"
#include "retarget/metrics/motion_metrics.h"

namespace ikeer::retarget {

Eigen::MatrixXd NamedPointTracks(const TrajectoryFk& fk, const std::vector<int>& points) {
  const int T = fk.frames();
  Eigen::MatrixXd out(T, 3 * static_cast<Eigen::Index>(points.size()));
  for (int t = 0; t < T; ++t) {
    const RobotData<double>& data = fk.frame(t);
    for (size_t i = 0; i < points.size(); ++i) {
      out.block<1, 3>(t, 3 * static_cast<Eigen::Index>(i)) =
          data.p_WP[static_cast<size_t>(points[i])].transpose();
    }
  }
  return out;
}

double TrajectoryGlobalMpjpe(const TrajectoryFk& fk, const KeypointMap& map,
                             const std::vector<int>& keypoints, const RetargetTargets& targets) {
  const int T = fk.frames();
  if (targets.frames() != T) {
    throw Error("G_MPJPE: the targets have " + std::to_string(targets.frames()) +
                " frames, the trajectory " + std::to_string(T));
  }
  std::vector<Eigen::Vector3d> p_robot, p_target;
  p_robot.reserve(static_cast<size_t>(T) * keypoints.size());
  p_target.reserve(p_robot.capacity());
  for (int t = 0; t < T; ++t) {
    const RobotData<double>& data = fk.frame(t);
    for (int k : keypoints) {
      const Keypoint& kp = map.keypoint(k);
      p_robot.push_back(data.X_WB[static_cast<size_t>(kp.body)] * kp.p_BP);
      p_target.push_back(targets.position(t, k));
    }
  }
  return GlobalMpjpe(p_robot, p_target);
}

}  // namespace ikeer::retarget
