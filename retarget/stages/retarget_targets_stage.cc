#include "retarget/stages/retarget_targets_stage.h"

#include <memory>
#include <string>

#include "curation/core/products.h"
#include "io/error.h"
#include "retarget/retarget_setup.h"

namespace ikeer::retarget {
namespace {

using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;

class RetargetTargetsStage : public curation::Stage {
 public:
  explicit RetargetTargetsStage(const curation::JobResources& r) : setup_(r.retarget) {
    Check(setup_ != nullptr,
          "retarget_targets: the job has no retarget set-up (set `robot:` in the job file)");
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.human) {
      return StageResult::Fail("no_human",
                               "retarget_targets needs the human joint frames (human_fk stage)");
    }
    if (seq.human->num_frames() == 0) {
      return StageResult::Fail("no_frames", "the motion has no frames");
    }
    const RetargetInputs& in = seq.retarget.emplace(ComputeRetargetInputs(*setup_, *seq.human));
    Metrics m;
    m["ground_z_m"] = in.contacts.ground_z;
    m["ground_shift_m"] = in.targets.ground_shift_z;
    m["ground_from_contacts"] =
        (in.targets.ground_from_contacts && in.contacts.levels_from_contacts) ? 1.0 : 0.0;
    m["contact_frac_left"] = in.contacts.contacts.col(0).mean();
    m["contact_frac_right"] = in.contacts.contacts.col(1).mean();
    m["scale_root"] = in.scaling.root_scale;
    for (const ChainScale& c : in.scaling.chains) m["scale_" + c.name] = c.scale;
    return StageResult::Keep(std::move(m));
  }

 private:
  const std::shared_ptr<const RetargetSetup> setup_;
};

}  // namespace

curation::StageInfo RetargetTargetsStageInfo() {
  curation::StageInfo info{
      "retarget_targets",
      "foot contacts, human->robot scaling and per-frame keypoint targets (the job's retarget: "
      "section), made once for every later stage",
      curation::ParamDecls(),
      [](const Params&, const curation::JobResources& r) {
        return std::make_unique<RetargetTargetsStage>(r);
      },
      {"human_fk"}};
  info.needs_products = {curation::kProductHuman};
  info.makes_products = {curation::kProductRetarget};
  return info;
}

}  // namespace ikeer::retarget
