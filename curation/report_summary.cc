#include "curation/report_sections.h"

#include <string>
#include <utility>
#include <vector>

#include "curation/run_layout.h"
#include "curation/svg_chart.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

std::string IncompleteBanner(const ReportPage& page, int64_t pending) {
  const json& complete = Member(page.in().stats, "complete");
  if (!complete.is_boolean() || complete.get<bool>()) return "";
  std::string tasks;
  const json& incomplete = Member(page.in().stats, "incomplete_tasks");
  if (incomplete.is_array()) {
    for (const json& t : incomplete) {
      if (!tasks.empty()) tasks += ", ";
      tasks += t.is_number_integer() ? TaskName(t.get<int>()) : AsString(t);
    }
  }
  return "<div class=\"banner warn\" id=\"incomplete-banner\"><b>Incomplete run.</b> " +
         (tasks.empty() ? std::string("Some tasks") : "Task(s) " + EscapeXml(tasks)) +
         " have not finished (" + std::to_string(pending) +
         " sequence(s) pending): the listings and this page cover only what is done. Resume "
         "the run, then <code>ikeer merge</code> and <code>ikeer report</code> again.</div>\n";
}

}  // namespace

std::string SummarySection(const ReportPage& page, bool plots_shown) {
  const RunInfo& run = page.in().run;
  const json& seq = Member(page.in().stats, "sequences");
  const int64_t kept = AsCount(Member(seq, "kept"), page.Where("sequences.kept"));
  const int64_t dropped = AsCount(Member(seq, "dropped"), page.Where("sequences.dropped"));
  const int64_t failed = AsCount(Member(seq, "failed"), page.Where("sequences.failed"));
  const int64_t pending = AsCount(Member(seq, "pending"), page.Where("sequences.pending"));
  int64_t total = AsCount(Member(seq, "total"), page.Where("sequences.total"));
  if (Member(seq, "total").is_null()) total = kept + dropped + failed + pending;
  const json& frames = Member(page.in().stats, "frames");
  const double hours = AsNumber(Member(page.in().stats, "kept_hours"), page.Where("kept_hours"));
  const std::string& job = run.job_name;
  const std::string& config_hash = run.config_hash;
  const std::string& robot_hash = run.robot_hash;

  std::string h = "<header id=\"summary\">\n<h1>ikeer run report: " + EscapeXml(job) + "</h1>\n";
  h += IncompleteBanner(page, pending);
  h += "<table class=\"kv\" id=\"run-info\">";
  auto kv = [&h](const std::string& k, const std::string& v_html) {
    h += "<tr><th>" + EscapeXml(k) + "</th><td>" + v_html + "</td></tr>";
  };
  kv("job", EscapeXml(job));
  kv("job file", "<code>" + EscapeXml(run.job_file) + "</code>");
  kv("config hash", "<code title=\"" + EscapeXml(config_hash) + "\">" +
                        EscapeXml(config_hash.substr(0, 12)) + "</code>");
  kv("robot hash", "<code title=\"" + EscapeXml(robot_hash) + "\">" +
                       EscapeXml(robot_hash.substr(0, 12)) + "</code>");
  kv("ikeer version", EscapeXml(run.ikeer_version));
  kv("tasks", EscapeXml(std::to_string(run.num_tasks)));
  h += "</table>\n";

  h += "<table class=\"totals\" id=\"totals\"><tr>";
  const std::vector<std::pair<std::string, std::string>> cells = {
      {"total", std::to_string(total)},
      {"kept", std::to_string(kept)},
      {"dropped", std::to_string(dropped)},
      {"failed", std::to_string(failed)},
      {"pending", std::to_string(pending)},
      {"hours kept", FormatFixed(hours, 3) + " h (" + FormatFixed(hours * 60.0, 1) + " min)"},
      {"samples",
       std::to_string(AsCount(Member(page.in().stats, "samples"), page.Where("samples")))},
      {"frames in", std::to_string(AsCount(Member(frames, "in"), page.Where("frames.in")))},
      {"frames kept", std::to_string(AsCount(Member(frames, "kept"), page.Where("frames.kept")))},
  };
  for (const auto& [k, v] : cells) h += "<th>" + EscapeXml(k) + "</th>";
  h += "</tr><tr>";
  for (const auto& [k, v] : cells) {
    h += "<td class=\"num\" data-key=\"" + EscapeXml(k) + "\">" + EscapeXml(v) + "</td>";
  }
  h += "</tr></table>\n";

  h += "<p class=\"conventions\"><b>How to read this page.</b> Counts are sequences unless "
       "stated. Metric distributions and the worst-sequence lists cover <i>kept</i> "
       "sequences (manifest.jsonl). A metric shown as <b>n/a</b> was null in the listing: ";
  h += EscapeXml(kNaExplanation);
  h += ". <b>Worst</b> means the highest value, except for metrics whose name contains "
       "\"ncc\", \"align\" or \"diversity\" (higher is better), where it means the lowest; "
       "ties are listed by id. Sequence ids link to their reports (reports/&lt;id&gt;.json) "
       "when the run wrote them";
  if (page.HasViewPage()) h += ", and &#9654; plays the sequence in the viewer page";
  h += ".</p>\n";

  h += "<nav><a href=\"#funnel\">Stage funnel</a> · <a href=\"#reasons\">Drop and fail "
       "reasons</a> · <a href=\"#metrics\">Metric distributions</a> · <a href=\"#worst\">Worst "
       "sequences</a>";
  if (plots_shown) h += " · <a href=\"#sequences\">Sequences over time</a>";
  if (page.HasWorkspace()) h += " · <a href=\"#workspace\">Workspace</a>";
  for (const ReportSection& s : page.opt().extra_sections) {
    h += " · <a href=\"#" + s.id + "\">" + EscapeXml(s.title) + "</a>";
  }
  h += "</nav>\n";

  h += "<details><summary>Job configuration (run.json)</summary><pre>" +
       EscapeXml(run.config.dump(2)) + "</pre></details>\n";
  h += "</header>\n";
  return h;
}

}  // namespace ikeer::curation
