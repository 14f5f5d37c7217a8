// Stage `ikeer_refine`: the IK-EER refinement (method.md step 3). Per sequence it rebuilds the
// ik_init targets (contacts, scaling, keypoint targets: the same deterministic functions) and
// refines every frame's root position and joints over windows (refine_solver.h), root
// orientation inherited from the human, minimising the weighted losses listed in the config:
//
//   - stage: ikeer_refine
//     params:
//       init: ik_init            # or `neutral`: start from the zero pose (no IK initialisation)
//       losses:                  # each {loss: <registered name>, weight: w, params: {...}}
//         - {loss: keypoints, weight: 1}
//         - {loss: energy_envelope, weight: 0.01}
//         - {loss: joint_limits, weight: 100, params: {margin: 0.02}}
//
// Loss names and their parameters are checked against the job's loss registry (built-ins,
// losses/builtin_losses.h, plus plug-ins) before any work starts (StageInfo::validate), with
// the file line and key path of the entry at fault.
//
// Metrics: pos_err_mean_m_before / _after (keypoints with a refine position weight, m),
// ncc_before / ncc_after (NCC(E_m, E_a) of the upper-body keypoints, the metric of
// retarget/metrics/energy_ncc.h over all frames; NaN without audio), limit_violation_rad (largest
// excursion beyond the URDF limits; 0 by construction), windows, iterations, cost_<loss>_initial /
// cost_<loss>_final (½ Σ r²).
#pragma once

#include "curation/core/stage.h"

namespace ikeer::retarget {

curation::StageInfo IkeerRefineStageInfo();

}  // namespace ikeer::retarget
