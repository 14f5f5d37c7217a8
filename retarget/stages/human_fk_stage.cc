#include "retarget/stages/human_fk_stage.h"

#include "curation/core/products.h"

#include "retarget/human_fk.h"
#include "retarget/smplx_body_model.h"

namespace ikeer::retarget {
namespace {

using curation::Params;
using curation::Sequence;
using curation::StageResult;

class HumanFkStage : public curation::Stage {
 public:
  HumanFkStage(const Params& p, const curation::JobResources& r) : body_model_(r.body_model.get()) {
    options_.hands = p.GetBool("hands");
    options_.face = p.GetBool("face");
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.motion) return StageResult::Fail("no_motion", "human_fk needs the load stage first");
    const SmplxSkeleton skeleton = SkeletonForMotion(*seq.motion, body_model_);
    seq.human = ComputeHumanKeypoints(*seq.motion, skeleton, options_);
    curation::Metrics m;
    m["body_model"] = body_model_ != nullptr ? 1 : 0;
    return StageResult::Keep(std::move(m));
  }

 private:
  const SmplxBodyModel* body_model_;
  HumanFkOptions options_;
};

}  // namespace

curation::StageInfo HumanFkStageInfo() {
  curation::ParamDecls d;
  d.Bool("hands", false, "also compute the 30 finger joints (25-54)")
      .Bool("face", false, "also compute jaw and eyes (22-24)");
  curation::StageInfo info{"human_fk",
                           "SMPL-X forward kinematics to global joints in the robot's Z-up frame",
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
