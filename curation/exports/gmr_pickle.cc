#include "curation/exports/gmr_pickle.h"

#include <Eigen/Geometry>
#include <cmath>

#include "curation/exports/python_pickle.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {

std::string EncodeGmrPickle(const retarget::RobotTrajectory& r, int begin, int end,
                            const retarget::RobotDescription& description,
                            const ModelOrder& order) {
  const retarget::RobotModel& model = description.model;
  const int T = end - begin;
  const int n = static_cast<int>(order.joints.size());
  const int B = static_cast<int>(order.bodies.size());
  std::vector<double> root_pos, root_rot, dof_pos, local_body_pos;
  root_pos.reserve(3 * T);
  root_rot.reserve(4 * T);
  dof_pos.reserve(static_cast<size_t>(n) * T);
  local_body_pos.reserve(static_cast<size_t>(3) * B * T);
  retarget::RobotData<double> data(model);
  for (int s = begin; s < end; ++s) {
    Eigen::Quaterniond q = r.R_WR[s].normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // the shards' hemisphere
    const Eigen::Matrix3d R_WR = q.toRotationMatrix();
    const Eigen::Vector3d p_WR = r.p_WR.row(s).transpose();
    const Eigen::VectorXd qs = r.q.row(s).transpose();
    retarget::ForwardKinematics(model, p_WR, R_WR, qs, &data);
    for (int i = 0; i < 3; ++i) root_pos.push_back(p_WR(i));
    for (double c : {q.x(), q.y(), q.z(), q.w()}) root_rot.push_back(c);
    for (int k : order.joints) dof_pos.push_back(qs(k));
    for (int b : order.bodies) {
      const Eigen::Vector3d p_RB = R_WR.transpose() * (data.X_WB[b].p - p_WR);
      for (int i = 0; i < 3; ++i) local_body_pos.push_back(p_RB(i));
    }
  }

  PickleWriter w;
  w.BeginDict();
  w.Str("fps");
  if (r.fps == std::floor(r.fps) && std::abs(r.fps) < 1e9) {
    w.Int(static_cast<int64_t>(r.fps));  // GMR writes an int
  } else {
    w.Float(r.fps);
  }
  w.Str("root_pos");
  w.Float64Array({T, 3}, root_pos);
  w.Str("root_rot");
  w.Float64Array({T, 4}, root_rot);
  w.Str("dof_pos");
  w.Float64Array({T, n}, dof_pos);
  w.Str("local_body_pos");
  w.Float64Array({T, B, 3}, local_body_pos);
  w.Str("link_body_list");
  w.StrList(order.body_names);
  w.EndDict();
  return w.Finish();
}

}  // namespace ikeer::curation
