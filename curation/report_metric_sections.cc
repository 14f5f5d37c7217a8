#include "curation/report_sections.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "curation/report_sequence_plots.h"
#include "curation/svg_chart.h"
#include "curation/view/view_data.h"
#include "io/error.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {
using nlohmann::json;

// Per-sample time plots when the run has few samples (ReportOptions::sequence_plots_max);
// sets *plots_shown so MetricsSection lists values instead of drawing one-bar histograms.
std::string SequencesSection(const ReportPage& page, bool* plots_shown) {
  const auto samples = view::ManifestSamples(page.in().manifest);
  if (samples.empty() || static_cast<int>(samples.size()) > page.opt().sequence_plots_max)
    return "";
  std::string h = "<section id=\"sequences\"><h2>Sequences over time</h2>\n";
  std::shared_ptr<const retarget::RobotDescription> robot = page.opt().robot;
  if (!robot) {
    // A run without a robot (human-only jobs) has nothing to plot: no section.
    const std::string yaml = AsString(Member(page.in().run.config, "robot"));
    if (yaml.empty()) return "";
    try {
      robot = std::make_shared<retarget::RobotDescription>(retarget::LoadRobotDescription(yaml));
    } catch (const Error& e) {
      return h + "<p class=\"na\">No time plots: " + EscapeXml(e.what()) + "</p></section>\n";
    }
  }
  const view::ViewRobot frames = view::RobotFromCapsules(robot->model, {}, "");
  h += "<p>Per kept sample: E_m (the upper-body links' motion energy) and E_a (the speech's "
       "log-mel energy), both z-normalised; the sole heights of the feet (shaded: in contact); "
       "and the source sequence with its kept pieces (green; dark: this sample) and the ranges "
       "cut away (red, with the stage/reason).</p>\n<div class=\"plots\">\n";
  for (const auto& [row, sample] : samples) {
    try {
      const view::ViewSample s =
          view::LoadViewSample(page.in().out_dir, *row, *sample, *robot, frames);
      h += "<figure class=\"sequence\">" +
           SequenceTimePlotSvg(s, !page.HasViewPage() ? "" : page.SampleHref(s.key)) +
           "</figure>\n";
      *plots_shown = true;
    } catch (const Error& e) {
      h += "<p class=\"na\">" + EscapeXml(sample->value("key", "")) + ": " + EscapeXml(e.what()) +
           "</p>\n";
    }
  }
  return h + "</div>\n</section>\n";
}

std::string MetricsSection(const ReportPage& page, const std::vector<MetricValues>& metrics,
                           bool plots_shown) {
  std::string h = "<section id=\"metrics\"><h2>Metric distributions (kept sequences)</h2>\n";
  if (metrics.empty()) {
    return h + "<p>The kept sequences carry no numeric metrics.</p></section>\n";
  }
  h += "<div class=\"grid\">\n";
  for (size_t i = 0; i < metrics.size(); ++i) {
    const MetricValues& m = metrics[i];
    std::vector<double> v;
    v.reserve(m.values.size());
    for (const auto& [x, id] : m.values) v.push_back(x);
    std::sort(v.begin(), v.end());
    h += "<figure class=\"metric\" id=\"metric-" + std::to_string(i) + "\" data-metric=\"" +
         EscapeXml(m.full()) + "\">";
    std::string caption = "n = " + std::to_string(v.size());
    if (v.empty()) {
      h += "<p class=\"na\"><b>" + EscapeXml(m.full()) + "</b>: no numeric values.</p>";
    } else {
      const size_t n = v.size();
      const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
      if (plots_shown) {
        // Few samples: their values, not a histogram of one or two bars.
        h += "<table class=\"values\"><caption>" + EscapeXml(m.full()) + "</caption>";
        for (const auto& [x, id] : m.values) {
          h += "<tr><td>" + EscapeXml(id) + "</td><td class=\"num\">" + EscapeXml(FormatNumber(x)) +
               "</td></tr>";
        }
        h += "</table>";
      } else {
        const int bins =
            page.opt().histogram_bins > 0 ? page.opt().histogram_bins : AutoBinCount(n);
        h += HistogramSvg(MakeHistogram(v, bins), m.full());
      }
      caption += " · min " + FormatNumber(v.front()) + " · median " + FormatNumber(median) +
                 " · max " + FormatNumber(v.back());
    }
    h += "<figcaption><span class=\"stats\">" + EscapeXml(caption) + "</span> · <span class=\"" +
         std::string(m.nulls ? "na " : "") + "nacount\" title=\"" + EscapeXml(kNaExplanation) +
         "\">" + NaText(m.nulls) + (m.nulls ? " (NaN, not defined)" : "") + "</span>";
    if (m.absent > 0) {
      h += " · <span class=\"absent\">not reported: " + std::to_string(m.absent) + "</span>";
    }
    h += "</figcaption></figure>\n";
  }
  return h + "</div>\n</section>\n";
}

std::string WorstSection(const ReportPage& page, const std::vector<MetricValues>& metrics) {
  std::string h = "<section id=\"worst\"><h2>Worst kept sequences per metric</h2>\n";
  if (metrics.empty()) return h + "<p>No metrics to rank.</p></section>\n";
  h += "<table id=\"worst-table\"><tr><th>metric</th><th>worst is</th><th>sequences (up to " +
       std::to_string(std::max(0, page.opt().worst_count)) + ")</th><th>not ranked</th></tr>\n";
  for (size_t i = 0; i < metrics.size(); ++i) {
    const MetricValues& m = metrics[i];
    const bool lowest = HigherIsBetter(m.metric);
    const auto ranked = WorstValues(m, page.opt().worst_count);
    std::string list = "<ol class=\"worst\">";
    for (const auto* p : ranked) {
      list += "<li>" + page.SequenceLink(p->second) + " <span class=\"value\">" +
              EscapeXml(FormatNumber(p->first)) + "</span></li>";
    }
    list += "</ol>";
    h += "<tr data-metric=\"" + EscapeXml(m.full()) + "\">" +
         Td("<a href=\"#metric-" + std::to_string(i) + "\">" + EscapeXml(m.full()) + "</a>") +
         Td(lowest ? "lowest (higher is better)" : "highest") + Td(ranked.empty() ? "–" : list) +
         Td(NaText(m.nulls), "num") + "</tr>\n";
  }
  return h + "</table>\n</section>\n";
}

}  // namespace ikeer::curation
