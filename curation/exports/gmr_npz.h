// The GMR layout as an .npz (`output.gmr_export`, kept for compatibility; the pickle that GMR's
// readers actually load is gmr_pickle.h):
//   fps () float64; root_pos (T,3) float64 (m, W); root_rot (T,4) float64 (x, y, z, w);
//   dof_pos (T,n) float64 (rad, robot.yaml order); dof_names (n,) <U; link_body_list (B,) <U
//   (the robot's moving bodies in RobotModel order, root first); local_body_pos (T,B,3)
//   float64: each body's origin in the root frame, p_RB = R_WRᵀ (p_WB − p_WR).
#pragma once

#include <string>

namespace ikeer::retarget {
struct RobotDescription;
struct RobotTrajectory;
}  // namespace ikeer::retarget

namespace ikeer::curation {

std::string EncodeGmrNpz(const retarget::RobotTrajectory& robot, int begin, int end,
                         const retarget::RobotDescription& description);

}  // namespace ikeer::curation
