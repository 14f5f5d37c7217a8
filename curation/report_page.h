// What every section of the run report (html_report.h) shares: the inputs and options, the
// links the page makes (to reports/<id>.json and to the `ikeer view` page, relative to the
// page's folder) and the small HTML helpers of its tables. Internal to the report: the
// sections are declared in report_sections.h, each rendered by its own file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "curation/html_report.h"
#include "curation/report_inputs.h"

namespace ikeer::curation {

class ReportPage {
 public:
  // `page_dir`: the folder the page is written to (its links are relative to it).
  ReportPage(const ReportInputs& in, const ReportOptions& opt,
             const std::filesystem::path& page_dir);

  const ReportInputs& in() const { return in_; }
  const ReportOptions& opt() const { return opt_; }

  // "<OUT>/stats.json: <key>": where a bad stats.json value is, for AsNumber / AsCount.
  std::string Where(const std::string& key) const { return stats_path_ + ": " + key; }
  // The sequence id, linked to its report when the run wrote one (job output.reports may be
  // off), followed by its ViewLink.
  std::string SequenceLink(const std::string& id) const;
  // "▶" to the sequence's first sample in the viewer page ("" without a page or a sample).
  std::string ViewLink(const std::string& id) const;
  // The viewer page's address of sample `key` (only meaningful with a viewer page).
  std::string SampleHref(const std::string& key) const;
  bool HasViewPage() const { return !view_href_.empty(); }
  // The folder has `ikeer workspace` outputs (workspace.svg or workspace.json).
  bool HasWorkspace() const { return !in_.workspace_svg.empty() || in_.workspace.is_object(); }

 private:
  const ReportInputs& in_;
  const ReportOptions& opt_;
  std::string reports_href_;
  std::string stats_path_;
  std::string view_href_;                            // "" = no viewer page
  std::map<std::string, std::string> first_sample_;  // sequence id -> its first sample's key
};

// Table cells and numbers as the page writes them.
std::string Td(const std::string& html, const std::string& cls = "");
std::string CountCell(int64_t v);                // a right-aligned count cell
std::string Percent(double part, double whole);  // "12.5%", "–" when whole is not positive
std::string NaText(int64_t n);                   // "n/a: 3"
// Percent-encodes a relative URL path, keeping '/' as the separator.
std::string UrlPath(const std::string& path);

// What a null (NaN) metric value means, as the page says it.
extern const char* const kNaExplanation;

}  // namespace ikeer::curation
