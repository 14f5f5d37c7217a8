#include "curation/core/products.h"

namespace ikeer::curation {

std::string ProductDescription(const std::string& p) {
  if (p == kProductMotion) return "the decoded motion";
  if (p == kProductAudio) return "the audio span, log-mel and audio energy";
  if (p == kProductHuman) return "the human's global joint frames";
  if (p == kProductRetarget) return "the retarget inputs: foot contacts, scaling, targets";
  if (p == kProductTrajectory) return "the robot trajectory";
  return "";
}

}  // namespace ikeer::curation
