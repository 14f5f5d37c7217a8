#include "curation/exports/gmr_arrays.h"

#include <Eigen/Geometry>

#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {

GmrArrays ComputeGmrArrays(const retarget::RobotTrajectory& r, int begin, int end,
                           const retarget::RobotModel& model, const std::vector<int>& joints,
                           const std::vector<int>& bodies) {
  const size_t T = static_cast<size_t>(end - begin);
  GmrArrays a;
  a.root_pos.reserve(3 * T);
  a.root_rot.reserve(4 * T);
  a.dof_pos.reserve(joints.size() * T);
  a.local_body_pos.reserve(3 * bodies.size() * T);
  retarget::RobotData<double> data(model);
  for (int s = begin; s < end; ++s) {
    Eigen::Quaterniond q = r.R_WR[s].normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // the shards' hemisphere
    const Eigen::Matrix3d R_WR = q.toRotationMatrix();
    const Eigen::Vector3d p_WR = r.p_WR.row(s).transpose();
    const Eigen::VectorXd qs = r.q.row(s).transpose();
    retarget::ForwardKinematics(model, p_WR, R_WR, qs, &data);
    for (int i = 0; i < 3; ++i) a.root_pos.push_back(p_WR(i));
    for (double c : {q.x(), q.y(), q.z(), q.w()}) a.root_rot.push_back(c);
    for (int k : joints) a.dof_pos.push_back(qs(k));
    for (int b : bodies) {
      const Eigen::Vector3d p_RB = R_WR.transpose() * (data.X_WB[b].p - p_WR);
      for (int i = 0; i < 3; ++i) a.local_body_pos.push_back(p_RB(i));
    }
  }
  return a;
}

}  // namespace ikeer::curation
