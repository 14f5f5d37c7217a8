// Planted feet held still: while the human foot is in contact, the robot foot's targets stay
// where that plant is, instead of following the scaled human ankle's drift.
//
// The human contact rule (ground_contact.h) calls a foot planted while its joints move less
// than 1 cm per frame at 30 fps, i.e. up to 0.3 m/s: real mocap feet drift and jitter that
// much while planted (on the CMU clips of ../shared, 1–5 cm over a plant, 0.03–0.07 m/s on
// average). Tracked as they are, the robot's soles slide on the floor at that speed (the skating
// metric counts every such frame), and the `skating` loss fights the targets instead of
// agreeing with them. So, per foot:
//
//   plants   maximal runs of contact frames; two runs of the same foot closer than 2r + 1
//            frames whose pins lie within kSamePlantM of each other are one plant (a contact
//            label flickering off for a frame or two is not a step)
//   pin      per plant and anchor keypoint k on that foot (keypoint_map.h: contact_side): the
//            mean target x, y over the plant's frames, and the mean heading ψ of the foot's
//            target rotation (the yaw of (R*_WF · R_WF_calibᵀ)'s x axis, circular mean)
//   v(t)     1 on the plant's frames (its gaps included), 1 − d / (r + 1) at d <= r frames
//            outside it, else 0 — the pin fades out while the foot is in the air, where a
//            lateral catch-up does not slide on the floor (the height ramp of
//            contact_weights.h lies inside the contact instead, so the foot is already lifting)
//   targets  p*_xy(t, k) ← (1 − v) p*_xy(t, k) + v · pin_xy;
//            R*_WF(t, k) ← R_z(v · wrap(ψ_pin − ψ(t))) · R*_WF(t, k)
// A frame within reach of two plants takes the nearer one (ties: the earlier). Heights are not
// touched here: grounding (retarget_targets.h) sets them.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/keypoint_map.h"

namespace ikeer::retarget {

class RetargetTargets;

// Two contact runs of one foot are one plant when their pins are closer than this (m).
inline constexpr double kSamePlantM = 0.03;

struct FootPlant {
  int side = 0;   // contact column: 0 left, 1 right
  int begin = 0;  // first frame
  int end = 0;    // one past the last frame
};

// The plants of every foot the map anchors, in (side, begin) order, after `PinPlantedFeet`
// merged flickers; `half_width` r as in contact_weights.h.
std::vector<FootPlant> FindFootPlants(const KeypointMap& map, const RetargetTargets& targets,
                                      const Eigen::MatrixXd& contacts, int half_width);

// Applies the pins to `targets` (above). `contacts` (T, 2) binary, T = targets->frames().
// Throws Error when the shapes disagree.
void PinPlantedFeet(const KeypointMap& map, const Eigen::MatrixXd& contacts, int half_width,
                    RetargetTargets* targets);

}  // namespace ikeer::retarget
