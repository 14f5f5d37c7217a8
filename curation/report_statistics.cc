#include "curation/report_statistics.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <tuple>

namespace ikeer::curation {

using nlohmann::json;

std::vector<MetricValues> CollectMetrics(const ReportInputs& inputs) {
  std::vector<MetricValues> metrics;
  // Stages in pipeline order (as stats.json lists them), unknown stages after, by name.
  std::map<std::string, size_t> rank;
  const json& stages = Member(inputs.stats, "stages");
  if (stages.is_array()) {
    for (const json& s : stages) rank.emplace(AsString(Member(s, "stage")), rank.size());
  }
  std::map<std::tuple<size_t, std::string, std::string>, MetricValues> by_key;
  for (const json& row : inputs.manifest) {
    const json& metrics = Member(row, "metrics");
    if (!metrics.is_object()) continue;
    const std::string id = row["id"].get<std::string>();
    for (const auto& [stage, values] : metrics.items()) {
      const auto r = rank.count(stage) ? rank.at(stage) : rank.size();
      for (const auto& [name, v] : values.items()) {
        if (!v.is_number() && !v.is_null()) continue;  // not a numeric metric
        MetricValues& m = by_key[{r, stage, name}];
        m.stage = stage;
        m.metric = name;
        if (v.is_null()) {
          ++m.nulls;
        } else {
          m.values.emplace_back(v.get<double>(), id);
        }
      }
    }
  }
  for (auto& [key, m] : by_key) {
    m.absent = static_cast<int64_t>(inputs.manifest.size()) -
               static_cast<int64_t>(m.values.size()) - m.nulls;
    metrics.push_back(std::move(m));
  }
  return metrics;
}

std::vector<const std::pair<double, std::string>*> WorstValues(const MetricValues& m, int count) {
  const bool lowest = HigherIsBetter(m.metric);
  std::vector<const std::pair<double, std::string>*> ranked;
  for (const auto& p : m.values) ranked.push_back(&p);
  std::sort(ranked.begin(), ranked.end(), [lowest](const auto* a, const auto* b) {
    if (a->first != b->first) return lowest ? a->first < b->first : a->first > b->first;
    return a->second < b->second;
  });
  ranked.resize(std::min(ranked.size(), static_cast<size_t>(std::max(0, count))));
  return ranked;
}

bool HigherIsBetter(const std::string& metric) {
  std::string lower = metric;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* word : {"ncc", "align", "diversity"}) {
    if (lower.find(word) != std::string::npos) return true;
  }
  return false;
}

}  // namespace ikeer::curation
