// The job's retargeting set-up and the per-sequence retarget inputs made from it.
//
// A job says once, in its `retarget:` section, how human motion maps onto its robot: the
// keypoint map and the foot-contact rule. OpenJob loads that into one RetargetSetup, shared
// read-only by every stage. The `retarget_targets` stage then makes, once per sequence, the
// RetargetInputs every later stage reads (ik_init and ikeer_refine track the targets,
// robot_attributes and retarget_metrics measure against them): the human's foot contacts, the
// human -> robot scaling and the per-frame targets. They are whole-sequence quantities (the
// ground shift and contact levels are statistics over all frames), so when the engine trims a
// sequence its pieces carry slices of these, never values rebuilt on the piece.
#pragma once

#include <string>

#include "retarget/ground_contact.h"
#include "retarget/human_fk.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/metric_point_sets.h"
#include "retarget/retarget_targets.h"

namespace ikeer::retarget {

struct RetargetSetup {
  std::string keypoint_map_file;  // absolute path of the map
  KeypointMap map;
  FootContactOptions contact;
  TargetOptions targets;  // grounded contact and its ramp
  // The metrics' point sets of the map (its `metrics:` section, parsed once when OpenJob loaded
  // the map): what retarget_metrics, robot_attributes, ikeer_refine, `ikeer eval` and the
  // viewer measure over.
  const MetricPointSets& metrics() const { return map.metrics(); }
};

struct RetargetInputs {
  FootContacts contacts;
  HumanScaling scaling;
  RetargetTargets targets;
};

// contacts -> scaling -> targets, as retarget_targets.h documents. Throws Error (from the parts).
RetargetInputs ComputeRetargetInputs(const RetargetSetup& setup, const HumanKeypoints& human);

// Frames [begin, end) of `in`: contact rows and targets sliced, scaling and the whole-sequence
// levels and ground shift kept.
RetargetInputs SliceRetargetInputs(const RetargetInputs& in, int begin, int end);

}  // namespace ikeer::retarget
