// The sections of the run report page (html_report.h), in page order, each rendered by its own
// file from the shared ReportPage (report_page.h). Each returns well-formed HTML (a <header> or
// <section> element, or "" when the section does not apply) and throws Error, naming the file
// and key, on an input value of the wrong type.
#pragma once

#include <string>
#include <vector>

#include "curation/report_page.h"
#include "curation/report_statistics.h"

namespace ikeer::curation {

// report_summary.cc: the title, the run (run.json), the totals (stats.json), an "incomplete
// run" banner, how to read the page, the navigation (`plots_shown`: the sequences section has
// plots) and the job's configuration.
std::string SummarySection(const ReportPage& page, bool plots_shown);

// report_funnel.cc: per stage, what reached it and what became of it (kept, dropped and failed
// by reason, cut into pieces under the trim policy), as stacked bars and a table with times.
std::string FunnelSection(const ReportPage& page);

// report_reasons.cc: every (decision, stage, reason) of rejected.jsonl with its count, shares
// and example sequences, after a banner when stats.json counts the reasons differently.
std::string ReasonsSection(const ReportPage& page);

// report_metric_sections.cc: with few kept samples (ReportOptions::sequence_plots_max), a time
// plot per sample (report_sequence_plots.h); sets *plots_shown when it drew one.
std::string SequencesSection(const ReportPage& page, bool* plots_shown);
// report_metric_sections.cc: per numeric metric of the kept sequences, a histogram (or, when
// the plots are shown, the values) with n, min, median, max and the n/a count.
std::string MetricsSection(const ReportPage& page, const std::vector<MetricValues>& metrics,
                           bool plots_shown);
// report_metric_sections.cc: the worst kept sequences per metric (WorstValues).
std::string WorstSection(const ReportPage& page, const std::vector<MetricValues>& metrics);

// report_workspace.cc: the robot's reach against the human's (`ikeer workspace`'s numbers and
// picture); "" when the folder has neither.
std::string WorkspaceSection(const ReportPage& page);

}  // namespace ikeer::curation
