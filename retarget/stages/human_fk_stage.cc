#include "retarget/stages/human_fk_stage.h"

#include "curation/core/products.h"
#include "curation/core/sequence_keypoints.h"
#include "retarget/human_fk.h"
#include "retarget/smplx_body_model.h"

namespace ikeer::retarget {
namespace {

using curation::Params;
using curation::Sequence;
using curation::StageResult;

class HumanFkStage : public curation::Stage {
 public:
  HumanFkStage(const Params& p, const curation::JobResources& r) : resources_(r) {
    options_.hands = p.GetBool("hands");
    options_.face = p.GetBool("face");
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.motion && !seq.joints) {
      return StageResult::Fail("no_motion", "human_fk needs the load stage first");
    }
    seq.human = curation::SequenceKeypoints(seq, resources_, options_);
    curation::Metrics m;
    m["body_model"] = seq.motion && resources_.body_model != nullptr ? 1 : 0;
    return StageResult::Keep(std::move(m));
  }

 private:
  const curation::JobResources& resources_;
  HumanFkOptions options_;
};

}  // namespace

curation::StageInfo HumanFkStageInfo() {
  curation::ParamDecls d;
  d.Bool("hands", false, "also compute the 30 finger joints (25-54)")
      .Bool("face", false, "also compute jaw and eyes (22-24)");
  curation::StageInfo info{"human_fk",
                           "the human's global joints in the robot's Z-up frame: SMPL-X FK, or a "
                           "skeleton's joint frames through the corpus's skeleton map",
                           std::move(d),
                           [](const Params& p, const curation::JobResources& r) {
                             return std::make_unique<HumanFkStage>(p, r);
                           },
                           {"load"}};
  info.needs_products = {curation::kProductMotion};
  info.makes_products = {curation::kProductHuman};
  return info;
}

}  // namespace ikeer::retarget
