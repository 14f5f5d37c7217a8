// LossContext's ways of adding costs to the window's problem (loss.h).
#include <string>

#include "io/error.h"
#include "retarget/stages/losses/loss.h"

namespace ikeer::retarget {

void LossContext::Add(ceres::CostFunction* cost, const std::vector<double*>& frames,
                      std::vector<bool> spans) const {
  if (layout == nullptr) {
    added->push_back(problem->AddResidualBlock(cost, nullptr, frames));
    return;
  }
  if (spans.empty()) spans = layout->AllSpans();
  auto* wrapped = new FrameBlockCost(cost, *layout, std::move(spans));
  std::vector<double*> blocks;
  blocks.reserve(frames.size() * wrapped->used_spans().size());
  for (double* frame : frames) {
    for (int s : wrapped->used_spans()) blocks.push_back(frame + layout->span(s).offset);
  }
  added->push_back(problem->AddResidualBlock(wrapped, nullptr, blocks));
}

void LossContext::AddOnSpans(ceres::CostFunction* cost,
                             const std::vector<double*>& span_blocks) const {
  added->push_back(problem->AddResidualBlock(cost, nullptr, span_blocks));
}

}  // namespace ikeer::retarget
