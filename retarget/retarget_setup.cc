#include "retarget/retarget_setup.h"

#include "io/error.h"

namespace ikeer::retarget {

RetargetInputs ComputeRetargetInputs(const RetargetSetup& setup, const HumanKeypoints& human) {
  RetargetInputs in;
  in.contacts = DetectFootContacts(human, setup.contact);
  in.scaling = ComputeHumanScaling(setup.map, human.skeleton());
  in.targets = ComputeRetargetTargets(setup.map, in.scaling, human, in.contacts, setup.targets);
  return in;
}

RetargetInputs SliceRetargetInputs(const RetargetInputs& in, int begin, int end) {
  const int T = in.targets.frames();
  Check(0 <= begin && begin < end && end <= T,
        "retarget inputs: frames [" + std::to_string(begin) + ", " + std::to_string(end) +
            ") are outside the sequence's " + std::to_string(T));
  Check(in.contacts.contacts.rows() == T && in.contacts.joint_contacts.rows() == T,
        "retarget inputs: contacts and targets disagree on the frame count");
  const int n = end - begin;
  RetargetInputs out;
  out.scaling = in.scaling;
  out.contacts = in.contacts;
  out.contacts.contacts = in.contacts.contacts.middleRows(begin, n);
  out.contacts.joint_contacts = in.contacts.joint_contacts.middleRows(begin, n);
  const int K = in.targets.num_keypoints();
  out.targets = RetargetTargets(in.targets.fps(), n, K);
  for (int t = 0; t < n; ++t) {
    out.targets.mutable_root_rotation(t) = in.targets.root_rotation(begin + t);
    for (int k = 0; k < K; ++k) {
      out.targets.mutable_position(t, k) = in.targets.position(begin + t, k);
      out.targets.mutable_rotation(t, k) = in.targets.rotation(begin + t, k);
    }
  }
  if (in.targets.contact_weights.rows() == T) {
    out.targets.contact_weights = in.targets.contact_weights.middleRows(begin, n);
  }
  out.targets.ground_shift_z = in.targets.ground_shift_z;
  out.targets.ground_from_contacts = in.targets.ground_from_contacts;
  out.targets.anchor_samples = in.targets.anchor_samples;
  return out;
}

}  // namespace ikeer::retarget
