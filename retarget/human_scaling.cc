#include "retarget/human_scaling.h"

#include "io/error.h"
#include "retarget/segment_calibration.h"

namespace ikeer::retarget {

HumanScaling ComputeHumanScaling(const KeypointMap& map, const SmplxSkeleton& skeleton) {
  HumanScaling out;
  for (const KeypointChain& c : map.chains()) {
    ChainScale s;
    s.name = c.name;
    s.robot_length = c.robot_length;
    out.chains.push_back(s);
  }
  for (const Keypoint& kp : map.keypoints()) {
    if (kp.offset != Keypoint::Offset::kScaled) continue;
    const int parent_joint = map.keypoint(kp.parent).human_joint;
    out.chains[static_cast<size_t>(kp.chain)].human_length +=
        (skeleton.rest_position(kp.human_joint) - skeleton.rest_position(parent_joint)).norm();
  }
  double leg_sum = 0.0;
  int legs = 0;
  for (size_t c = 0; c < out.chains.size(); ++c) {
    ChainScale& s = out.chains[c];
    if (const std::optional<double> fixed = map.chains()[c].scale) {
      s.scale = *fixed;
      s.from_config = true;
    } else {
      if (!(s.human_length > 0.0)) {
        throw Error("keypoint map " + map.path().string() + ": chain '" + s.name +
                    "' has zero length on the human skeleton (" + skeleton.source() + ")");
      }
      s.scale = s.robot_length / s.human_length;
    }
    if (map.chains()[c].reaches_foot) {
      leg_sum += s.scale;
      ++legs;
    }
  }
  if (const std::optional<double> fixed = map.root_scale()) {
    out.root_scale = *fixed;
    out.root_from_config = true;
  } else {
    if (legs == 0) {
      throw Error("keypoint map " + map.path().string() +
                  ": root_scale is auto but no chain reaches a robot foot; give a number");
    }
    out.root_scale = leg_sum / legs;
  }
  out.segment_calibration = ComputeSegmentCalibration(map, skeleton);
  return out;
}

}  // namespace ikeer::retarget
