#include "curation/stage_graph.h"

#include <map>
#include <string>

#include "io/error.h"

namespace ikeer::curation {

std::vector<StageConfig> OrderStages(const std::vector<StageConfig>& written) {
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < written.size(); ++i) index[written[i].id] = i;
  for (const StageConfig& s : written) {
    for (const std::string& n : s.needs) {
      if (index.count(n) == 0) {
        throw Error("stage '" + s.id + "' needs '" + n + "', which is not in this job");
      }
      if (n == s.id) throw Error("stage '" + s.id + "' needs itself");
    }
  }
  std::vector<bool> done(written.size(), false);
  std::vector<StageConfig> order;
  while (order.size() < written.size()) {
    bool progressed = false;
    for (size_t i = 0; i < written.size(); ++i) {
      if (done[i]) continue;
      bool ready = true;
      for (const std::string& n : written[i].needs) ready = ready && done[index[n]];
      if (!ready) continue;
      done[i] = true;
      order.push_back(written[i]);
      progressed = true;
      break;  // restart from the first written stage: keeps the order stable
    }
    if (!progressed) {
      // Walk needs from any remaining stage until a stage repeats: that is a cycle.
      size_t start = 0;
      while (done[start]) ++start;
      std::vector<size_t> path{start};
      std::map<size_t, size_t> seen{{start, 0}};
      while (true) {
        const StageConfig& s = written[path.back()];
        size_t next = 0;
        for (const std::string& n : s.needs) {
          if (!done[index[n]]) {
            next = index[n];
            break;
          }
        }
        if (seen.count(next)) {
          std::string cycle;
          for (size_t k = seen[next]; k < path.size(); ++k) cycle += written[path[k]].id + " -> ";
          throw Error("the stages' needs form a cycle: " + cycle + written[next].id);
        }
        seen[next] = path.size();
        path.push_back(next);
      }
    }
  }
  return order;
}

}  // namespace ikeer::curation
