// The retargeted-motion CSV of Unitree's LAFAN1 retargeting dataset and GMR's
// `batch_gmr_pkl_to_csv`, which mjlab's and BeyondMimic's `csv_to_npz` read with
// `np.loadtxt(f, delimiter=",")`: no header, one row per frame at the motion's rate (given to
// those tools separately, e.g. --input_fps 30), columns
//   root_pos (3, m, W) | root_quat (4, x y z w, w >= 0) | dof_pos (n, rad, robot.yaml order =
//   the SDK motor order).
// Numbers are written in the shortest form that reads back as the same double (std::to_chars),
// so np.loadtxt returns exactly the trajectory's values.
#pragma once

#include <string>

namespace ikeer::retarget {
struct RobotTrajectory;
}

namespace ikeer::curation {

std::string EncodeRetargetedCsv(const retarget::RobotTrajectory& robot, int begin, int end);

}  // namespace ikeer::curation
