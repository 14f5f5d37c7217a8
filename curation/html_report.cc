#include "curation/html_report.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "curation/report_inputs.h"
#include "curation/report_page.h"
#include "curation/report_sections.h"
#include "curation/report_statistics.h"
#include "curation/svg_chart.h"
#include "io/atomic_file.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

namespace fs = std::filesystem;

// The caller's sections need ids of their own: valid anchors, unused by the built-in sections.
void CheckSections(const ReportOptions& opt) {
  std::set<std::string> ids = {"summary", "funnel",    "reasons",  "metrics",
                               "worst",   "workspace", "sequences"};
  for (const ReportSection& s : opt.extra_sections) {
    const bool valid = !s.id.empty() && std::all_of(s.id.begin(), s.id.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    });
    if (!valid) {
      throw Error("report section \"" + s.title + "\": id \"" + s.id +
                  "\" must be non-empty [A-Za-z0-9_-]");
    }
    if (s.id.rfind("metric-", 0) == 0 || !ids.insert(s.id).second) {
      throw Error("report section \"" + s.title + "\": id \"" + s.id +
                  "\" is already used on the page");
    }
  }
}

std::string Css() {
  return "<style>\n"
         "body{font-family:sans-serif;font-size:14px;color:#222;margin:1.5em auto;"
         "max-width:1200px;padding:0 1em}\n"
         "h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;"
         "padding-bottom:.2em;margin-top:1.6em}\n"
         "table{border-collapse:collapse;margin:.6em 0}"
         "th,td{border:1px solid #ddd;padding:3px 7px;text-align:left;vertical-align:top}\n"
         "th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
         "table.kv th{width:9em}code{font-size:.92em}\n"
         ".banner{padding:.6em 1em;margin:.8em 0;border-radius:4px}"
         ".warn{background:#fdecea;border:1px solid #e0a09a}\n"
         ".conventions{background:#f7f7fb;border-left:4px solid #99a;padding:.5em .8em}\n"
         "nav{margin:.8em 0}\n"
         "ul.reasons,ul.examples{margin:0;padding-left:1.1em}"
         "ol.worst{margin:0;padding-left:1.6em}\n"
         ".details{color:#555;font-size:.9em}.more{color:#777;list-style:none}\n"
         ".swatch{display:inline-block;width:.8em;height:.8em;margin-right:.3em;"
         "vertical-align:middle}\n"
         "tr.fail td:first-child{color:#a93226;font-weight:bold}\n"
         ".grid{display:flex;flex-wrap:wrap;gap:10px}"
         "figure.metric{margin:0;border:1px solid #e3e3e3;padding:6px;width:300px}\n"
         "figcaption{font-size:.85em;color:#444}.na{color:#a93226}\n"
         "figure.sequence{margin:0}.plots{display:flex;flex-wrap:wrap;gap:8px}"
         "table.values{font-size:.85em;margin:0}table.values caption{text-align:left}"
         "a.view{text-decoration:none}\n"
         "figure.workspace{margin:.6em 0}figure.workspace svg{max-width:100%;height:auto}\n"
         "pre{background:#f6f6f6;padding:.6em;overflow:auto;max-height:30em}\n"
         "footer{margin-top:2em;color:#777;font-size:.85em}\n"
         "</style>\n";
}

}  // namespace

std::string RenderHtmlReport(const ReportInputs& inputs, const ReportOptions& options,
                             const fs::path& page_dir) {
  const ReportPage page(inputs, options, page_dir);
  CheckSections(options);
  const std::vector<MetricValues> metrics = CollectMetrics(inputs);
  bool plots_shown = false;
  const std::string sequences = SequencesSection(page, &plots_shown);
  std::string body;
  body += SummarySection(page, plots_shown);
  body += FunnelSection(page);
  body += ReasonsSection(page);
  body += sequences;
  body += MetricsSection(page, metrics, plots_shown);
  body += WorstSection(page, metrics);
  body += WorkspaceSection(page);
  for (const ReportSection& s : options.extra_sections) {
    body += "<section id=\"" + s.id + "\" class=\"extra\"><h2>" + EscapeXml(s.title) + "</h2>\n" +
            s.html + "\n</section>\n";
  }
  body += "<footer>Written by ikeer " + EscapeXml(IKEER_VERSION) +
          " (<code>ikeer report</code>) from run.json, stats.json, manifest.jsonl and "
          "rejected.jsonl" +
          std::string(page.HasWorkspace() ? " (and workspace/ from <code>ikeer workspace</code>)"
                                          : "") +
          " of this run folder.</footer>\n";

  const std::string& job = inputs.run.job_name;
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  html += "<title>ikeer report: " + EscapeXml(job) + "</title>\n";
  html += Css();
  html += "</head>\n<body>\n" + body + "</body>\n</html>\n";
  return html;
}
fs::path WriteHtmlReport(const fs::path& out_dir, const ReportOptions& options) {
  const ReportInputs inputs = LoadReportInputs(out_dir);
  const fs::path output = options.output.empty() ? out_dir / "report.html" : options.output;
  fs::path dir = output.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(output.string() + ": folder does not exist");
  io::WriteFileAtomically(output, RenderHtmlReport(inputs, options, dir));
  return output;
}

}  // namespace ikeer::curation
