// Fuzz target: a BVH file (io/bvh.h ParseBvh), then what a BVH job does with it
// (io/bvh_corpus.cc): the frame rate, frame access, the rest height and the forward kinematics
// (io/bvh_fk.h) with the subject-height scale a job without unit_m uses, and with a fixed unit.
// Input layout: the BVH file itself (so any real file is a seed).
//
// The limits are reached too: each input is also parsed with small BvhLimits, which a
// 16 kB input can exceed (joints, depth, frames, name length, bytes). Limits may only refuse:
// what parses under the small limits must parse identically under the defaults, else the
// target aborts (a property, not just "no crash").
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "fuzz_util.h"
#include "io/bvh.h"
#include "io/bvh_fk.h"
#include "io/joint_motion.h"

namespace {

using ikeer::io::BvhFile;

bool SameParse(const BvhFile& a, const BvhFile& b) {
  if (a.joints.size() != b.joints.size() || a.num_channels != b.num_channels ||
      a.num_frames != b.num_frames || a.header_frames != b.header_frames ||
      a.frame_time_s != b.frame_time_s || a.values != b.values) {
    return false;
  }
  for (size_t j = 0; j < a.joints.size(); ++j) {
    const auto &x = a.joints[j], &y = b.joints[j];
    if (x.name != y.name || x.parent != y.parent || x.end_site != y.end_site ||
        x.offset != y.offset || x.channels != y.channels || x.first_column != y.first_column) {
      return false;
    }
  }
  return true;
}

// What a job reads of the parse: every value through the accessor, the rate, joint lookup.
void Walk(const BvhFile& bvh) {
  double sum = 0;
  for (int t = 0; t < bvh.num_frames; ++t) {
    for (int c = 0; c < bvh.num_channels; ++c) sum += bvh.value(t, c);
  }
  if (!std::isfinite(bvh.fps()) || !(bvh.fps() > 0)) {
    ikeer::fuzz::Unexpected("a parsed BVH with a frame rate that is not a positive number");
  }
  for (const auto& j : bvh.joints) {
    if (j.parent >= 0 && bvh.JointIndex(bvh.joints[j.parent].name) != j.parent) {
      ikeer::fuzz::Unexpected("joint names of a parsed BVH are not unique");
    }
  }
  (void)sum;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ikeer;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  io::BvhLimits small;
  small.max_file_bytes = 8192;
  small.max_joints = 24;
  small.max_depth = 6;
  small.max_frames = 40;
  small.max_name_bytes = 24;
  std::optional<BvhFile> limited;
  IKEER_FUZZ_EXPECT_ERROR({ limited = io::ParseBvh(text, "small.bvh", small); });

  IKEER_FUZZ_EXPECT_ERROR({
    const BvhFile bvh = io::ParseBvh(text, "fuzz.bvh");
    Walk(bvh);
    if (limited && !SameParse(*limited, bvh)) {
      fuzz::Unexpected("the parse under small BvhLimits differs from the parse under the defaults");
    }
    io::BvhFkOptions by_height;  // a job with subject_height_m (CMU-like), Y up
    by_height.subject_height_m = 1.75;
    (void)io::BvhRestHeight(bvh, io::Axis::kPosZ);
    IKEER_FUZZ_EXPECT_ERROR({
      const io::JointMotion m = io::BvhForwardKinematics(bvh, by_height);
      if (m.num_frames != bvh.num_frames ||
          m.p_WJ.size() != static_cast<size_t>(m.num_frames) * m.names.size()) {
        fuzz::Unexpected("BVH FK: the motion's size differs from the file's frames x joints");
      }
    });
    io::BvhFkOptions in_cm;  // a Z-up file in centimetres whose positions add to the offsets
    in_cm.unit_m = 0.01;
    in_cm.up = io::Axis::kPosZ;
    in_cm.forward = io::DefaultForward(in_cm.up);
    in_cm.position_channels = io::PositionChannels::kAddToOffset;
    (void)io::BvhForwardKinematics(bvh, in_cm);
  });
  return 0;
}
