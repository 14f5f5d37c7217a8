#include "io/bvh_corpus.h"

#include <filesystem>

#include "io/bvh.h"

namespace ikeer::io {

BvhCorpus BvhCorpus::Open(const std::string& root, const CorpusOptions& o) {
  BvhCorpus c;
  c.root_ = std::filesystem::absolute(root).lexically_normal().string();
  c.fk_.unit_m = o.unit_m;
  c.fk_.subject_height_m = o.subject_height_m;
  if (!o.up.empty()) c.fk_.up = ParseAxis(o.up, "corpus.up");
  c.fk_.forward =
      o.forward.empty() ? DefaultForward(c.fk_.up) : ParseAxis(o.forward, "corpus.forward");
  BvhToRobotRotation(c.fk_.up, c.fk_.forward);  // Error now, not per file, if not perpendicular
  Check((c.fk_.unit_m > 0) || (c.fk_.subject_height_m > 0),
        "corpus: a bvh corpus needs unit_m (metres per file unit) or subject_height_m");
  c.sequences_ = ListMotionFiles(root, ".bvh", &c.problems_);
  return c;
}

SourceMotion BvhCorpus::LoadSource(const SequenceRef& ref, std::string* sha256) const {
  const BvhFile bvh = ReadBvhFile(ref.motion_path, BvhLimits{}, sha256);
  SourceMotion out;
  out.joints = BvhForwardKinematics(bvh, fk_);
  out.skeleton = "bvh";
  out.warnings = bvh.warnings;
  return out;
}

}  // namespace ikeer::io
