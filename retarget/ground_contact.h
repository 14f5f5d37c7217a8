// The human's foot contacts and ground, from the global joint positions of one sequence: which
// frames each foot is planted on, and the height at which the foot joints rest on the floor.
// Retargeting places the robot's soles on that floor and the metrics (foot contact distance,
// skating) are evaluated on those frames.
//
//   const FootContacts c = DetectFootContacts(human);   // BEAT2 defaults
//   c.contacts(t, 0);   // 1 when the left foot is in contact at frame t (column 1: right)
//
// The rule (BEAT2 / EMAGE style, plus PHUMA's height band), for each of the four contact
// joints (left_ankle 7, right_ankle 8, left_foot 10, right_foot 11):
//   still(t)   = |p(t+1) − p(t)| < max_step_m · 30 / fps      (last frame: |p(T−1) − p(T−2)|)
//   level      = ground level of the joint kind (ankles, feet: both sides pooled): the median
//                height over still frames within ±height_band_m of their 10th percentile, so
//                a foot held still in the air does not lift the floor
//   contact(t) = still(t) and |z(t) − level| <= height_band_m
// A foot is in contact when its ankle or its foot joint is (heel or ball planted).
// Without any still frame the level falls back to the kind's 5th height percentile over all
// frames (`levels_from_contacts` = false).
// `ground_z` is the foot joints' level: the floor as the foot joints see it (W frame, m).
#pragma once

#include <Eigen/Core>

#include "retarget/human_fk.h"

namespace ikeer::retarget {

struct FootContactOptions {
  double max_step_m = 0.01;      // per frame at 30 fps (0.3 m/s); scaled by 30 / fps
  double height_band_m = 0.025;  // ± around the level (PHUMA)
};

struct FootContacts {
  Eigen::MatrixXd contacts;        // (T, 2) left, right: 1 = in contact, 0 = not
  Eigen::MatrixXd joint_contacts;  // (T, 4) left_ankle, right_ankle, left_foot, right_foot
  double ankle_level_z = 0.0;      // where the ankle joints rest (W z, m)
  double foot_level_z = 0.0;       // where the foot joints rest
  double ground_z = 0.0;           // = foot_level_z
  bool levels_from_contacts = true;
};

// The SMPL-X joints the rule uses, in joint_contacts column order.
inline constexpr int kContactJoints[4] = {7, 8, 10, 11};

// Throws Error when `human` lacks a contact joint or has no frames.
FootContacts DetectFootContacts(const HumanKeypoints& human,
                                const FootContactOptions& options = {});

}  // namespace ikeer::retarget
