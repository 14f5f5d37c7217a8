#include "curation/core/sequence.h"

namespace ikeer::curation {

Metrics Sequence::AllMetrics() const {
  Metrics all;
  for (const StageOutcome& o : outcomes) {
    for (const auto& [name, value] : o.metrics) all[o.stage + "." + name] = value;
  }
  return all;
}

}  // namespace ikeer::curation
