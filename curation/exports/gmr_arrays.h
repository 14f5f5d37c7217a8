// The arrays of GMR's retargeted-motion layout, shared by its two containers (gmr_npz.h, the
// .npz; gmr_pickle.h, the pickle GMR's readers load): per frame the root position (m, W), the
// root quaternion (x, y, z, w; the shards' hemisphere, w >= 0), the joint angles in `joints`
// order and each of `bodies`' origins in the root frame, p_RB = R_WRᵀ (p_WB − p_WR), from the
// robot's FK.
#pragma once

#include <vector>

namespace ikeer::retarget {
class RobotModel;
struct RobotTrajectory;
}  // namespace ikeer::retarget

namespace ikeer::curation {

struct GmrArrays {
  std::vector<double> root_pos;        // (T, 3)
  std::vector<double> root_rot;        // (T, 4)
  std::vector<double> dof_pos;         // (T, joints)
  std::vector<double> local_body_pos;  // (T, bodies, 3)
};

// Frames [begin, end) of `r`; `joints` are q indices, `bodies` RobotModel body indices.
GmrArrays ComputeGmrArrays(const retarget::RobotTrajectory& r, int begin, int end,
                           const retarget::RobotModel& model, const std::vector<int>& joints,
                           const std::vector<int>& bodies);

}  // namespace ikeer::curation
