// Human -> robot size scaling, per keypoint chain, for one subject: the ratio of the robot's
// segment lengths (FK at the keypoint map's calibration pose) to the subject's bone lengths
// (the rest skeleton the human FK ran on), so a tall speaker and a short one both map onto the
// robot's limbs. A number in the map's `chains:` / `root_scale:` overrides the derived value.
//
//   const HumanScaling s = ComputeHumanScaling(map, human.skeleton());
//   s.chains[c].scale;   // scale of map.chains()[c]
//   s.root_scale;        // scales the root's (pelvis') trajectory
//
// Definitions (segments are keypoint -> parent pairs with `chain: <c>`):
//   human_length(c) = Σ |J_k − J_parent(k)|   rest joint positions (bone lengths when adjacent)
//   robot_length(c) = Σ |p_k − p_parent(k)|   robot keypoint positions at calibration
//   scale(c)        = robot_length(c) / human_length(c)
//   root_scale      = mean scale of the chains that reach a robot foot (the legs), because the
//                     pelvis moves (sways, steps, bobs) by the legs' lengths.
// The same subject's segment calibration (segment_calibration.h: the rotations that map its
// rest limbs onto the robot's calibration pose) is carried along, as the targets need both.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "retarget/keypoint_map.h"
#include "retarget/smplx_skeleton.h"

namespace ikeer::retarget {

struct ChainScale {
  std::string name;
  double robot_length = 0.0;  // m
  double human_length = 0.0;  // m
  double scale = 1.0;         // what the targets use
  bool from_config = false;   // the map gave the number (robot/human lengths are informative)
};

struct HumanScaling {
  std::vector<ChainScale> chains;  // in map.chains() order
  double root_scale = 1.0;
  bool root_from_config = false;
  // R_cal per keypoint, in map order (segment_calibration.h); identity for unscaled ones.
  std::vector<Eigen::Matrix3d> segment_calibration;
};

// Throws Error when an auto chain has zero human length, or when the root scale is auto and
// no chain reaches a foot (naming the map file).
HumanScaling ComputeHumanScaling(const KeypointMap& map, const SmplxSkeleton& skeleton);

}  // namespace ikeer::retarget
