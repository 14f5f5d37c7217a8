// GMR's motion pickle (YanjieZe/GMR `scripts/smplx_to_robot*.py`), the file MimicKit's
// `gmr_to_mimickit`, Legged Lab's GMR converter and TWIST read with `pickle.load`:
//   fps             int (float when the rate is not whole)   frames per second
//   root_pos        (T, 3) float64   pelvis position p_WR (m, W)
//   root_rot        (T, 4) float64   pelvis orientation, (x, y, z, w), w >= 0
//   dof_pos         (T, n) float64   joint angles (rad) in the simulator's model order (GMR's
//                                    qpos[7:]; on the G1 that is the SDK order)
//   local_body_pos  (T, B, 3) float64  each body's origin in the root frame,
//                                    R_WRᵀ (p_WB − p_WR) (GMR: FK with the root at the origin)
//   link_body_list  list of B str    the bodies of local_body_pos, model order, root first
// The arrays are real numpy arrays (see python_pickle.h for why they load under numpy 1 and 2).
#pragma once

#include <string>

#include "curation/exports/model_order.h"

namespace ikeer::retarget {
struct RobotDescription;
struct RobotTrajectory;
}  // namespace ikeer::retarget

namespace ikeer::curation {

std::string EncodeGmrPickle(const retarget::RobotTrajectory& robot, int begin, int end,
                            const retarget::RobotDescription& description, const ModelOrder& order);

}  // namespace ikeer::curation
