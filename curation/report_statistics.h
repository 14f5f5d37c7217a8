// The numbers of the run report (html_report.h) computed from its inputs: every numeric metric of
// the kept sequences with its values, n/a count and absent count, and the worst sequences per
// metric under the page's conventions (see html_report.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "curation/report_inputs.h"

namespace ikeer::curation {

struct MetricValues {
  std::string stage, metric;
  std::vector<std::pair<double, std::string>> values;  // (value, sequence id)
  int64_t nulls = 0;
  int64_t absent = 0;  // kept rows without this metric (the stage did not report it)
  std::string full() const { return stage + "." + metric; }
};

// The numeric metrics of the manifest's rows, stages in pipeline order (as stats.json lists
// them; unknown stages after, by name), metrics by name within a stage.
std::vector<MetricValues> CollectMetrics(const ReportInputs& inputs);

// The `count` worst values of `m`, worst first (ties by id).
std::vector<const std::pair<double, std::string>*> WorstValues(const MetricValues& m, int count);

// True when a larger value of the metric is better (see html_report.h). `metric` is the
// metric's own name, without the stage ("energy_ncc", not "ik.energy_ncc").
bool HigherIsBetter(const std::string& metric);

}  // namespace ikeer::curation
