#include "curation/exports/gmr_npz.h"

#include <Eigen/Geometry>

#include "io/npy.h"
#include "io/npz.h"
#include "retarget/robot_description.h"
#include "retarget/robot_kinematics.h"
#include "retarget/robot_trajectory.h"

namespace ikeer::curation {

std::string EncodeGmrNpz(const retarget::RobotTrajectory& r, int begin, int end,
                         const retarget::RobotDescription& description) {
  const retarget::RobotModel& model = description.model;
  const int T = end - begin;
  const int B = model.num_bodies();
  const int nq = static_cast<int>(r.q.cols());
  std::vector<double> root_pos, root_rot, dof_pos, local_body_pos;
  root_pos.reserve(3 * T);
  root_rot.reserve(4 * T);
  dof_pos.reserve(static_cast<size_t>(nq) * T);
  local_body_pos.reserve(static_cast<size_t>(3) * B * T);
  retarget::RobotData<double> data(model);
  for (int s = begin; s < end; ++s) {
    Eigen::Quaterniond q = r.R_WR[s].normalized();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::Matrix3d R_WR = q.toRotationMatrix();
    const Eigen::Vector3d p_WR = r.p_WR.row(s).transpose();
    const Eigen::VectorXd qs = r.q.row(s).transpose();
    retarget::ForwardKinematics(model, p_WR, R_WR, qs, &data);
    for (int i = 0; i < 3; ++i) root_pos.push_back(p_WR(i));
    for (double c : {q.x(), q.y(), q.z(), q.w()}) root_rot.push_back(c);
    for (int j = 0; j < nq; ++j) dof_pos.push_back(qs(j));
    for (int b = 0; b < B; ++b) {
      const Eigen::Vector3d p_RB = R_WR.transpose() * (data.X_WB[b].p - p_WR);
      for (int i = 0; i < 3; ++i) local_body_pos.push_back(p_RB(i));
    }
  }
  std::vector<std::string> bodies;
  for (const auto& body : model.bodies()) bodies.push_back(body.link);
  std::vector<std::pair<std::string, io::NpyArray>> arrays;
  arrays.emplace_back("fps", io::NpyArray::ScalarFloat64(r.fps));
  arrays.emplace_back("root_pos", io::NpyArray::FromDoubles({T, 3}, root_pos));
  arrays.emplace_back("root_rot", io::NpyArray::FromDoubles({T, 4}, root_rot));
  arrays.emplace_back("dof_pos", io::NpyArray::FromDoubles({T, nq}, dof_pos));
  arrays.emplace_back(
      "dof_names", io::NpyArray::FromStrings({static_cast<int64_t>(description.joint_names.size())},
                                             description.joint_names));
  arrays.emplace_back("link_body_list",
                      io::NpyArray::FromStrings({static_cast<int64_t>(bodies.size())}, bodies));
  arrays.emplace_back("local_body_pos", io::NpyArray::FromDoubles({T, B, 3}, local_body_pos));
  return io::SerializeNpz(arrays, io::NpzCompression::kStored);
}

}  // namespace ikeer::curation
