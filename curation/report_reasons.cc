#include "curation/report_sections.h"

#include <algorithm>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "curation/svg_chart.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

// stats.json and rejected.jsonl are written together by the merge; when they disagree the
// folder was edited or is mid-merge, and a person should not trust either number blindly.
std::string Consistency(const ReportPage& page, const std::map<std::string, int64_t>& listed) {
  const json& counted = Member(page.in().stats, "drop_reasons");
  if (!counted.is_object()) return "";
  std::map<std::string, std::pair<int64_t, int64_t>> both;  // key -> (stats, rows)
  for (const auto& [key, n] : counted.items()) {
    both[key].first = AsCount(n, page.Where("drop_reasons." + key));
  }
  for (const auto& [key, n] : listed) both[key].second = n;
  std::string items;
  for (const auto& [key, c] : both) {
    if (c.first == c.second) continue;
    items += "<li><code>" + EscapeXml(key) + "</code>: stats.json " + std::to_string(c.first) +
             ", rejected.jsonl " + std::to_string(c.second) + "</li>";
  }
  if (items.empty()) return "";
  return "<div class=\"banner warn\" id=\"mismatch-banner\"><b>stats.json and rejected.jsonl "
         "disagree</b> (re-run <code>ikeer merge</code>):<ul>" +
         items + "</ul></div>\n";
}

}  // namespace

std::string ReasonsSection(const ReportPage& page) {
  struct Group {
    std::vector<const json*> rows;
  };
  // (decision, stage, reason) -> rows, in file order (sorted by id by the merge).
  std::map<std::tuple<std::string, std::string, std::string>, Group> groups;
  std::map<std::string, int64_t> listed;  // "stage/reason" -> rows in rejected.jsonl
  for (const json& row : page.in().rejected) {
    const std::string decision = AsString(Member(row, "decision"));
    const std::string stage = AsString(Member(row, "stage"));
    const std::string reason = AsString(Member(row, "reason"));
    groups[{decision, stage, reason}].rows.push_back(&row);
    ++listed[stage + "/" + reason];
  }
  std::vector<std::pair<const std::tuple<std::string, std::string, std::string>*, const Group*>>
      order;
  for (const auto& [key, g] : groups) order.emplace_back(&key, &g);
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.second->rows.size() > b.second->rows.size();
  });

  const json& seq = Member(page.in().stats, "sequences");
  const double total =
      static_cast<double>(AsCount(Member(seq, "total"), page.Where("sequences.total")));
  const double rejected = static_cast<double>(page.in().rejected.size());
  std::string h = "<section id=\"reasons\"><h2>Drop and fail reasons</h2>\n";
  h += Consistency(page, listed);
  if (order.empty()) return h + "<p>No sequence was dropped or failed.</p></section>\n";
  h += "<table id=\"reasons-table\"><tr><th>decision</th><th>stage</th><th>reason</th>"
       "<th>count</th><th>share of rejected</th><th>share of all</th><th>examples (up to " +
       std::to_string(std::max(0, page.opt().max_examples)) + ")</th></tr>\n";
  for (const auto& [key, g] : order) {
    const auto& [decision, stage, reason] = *key;
    const size_t n = g->rows.size();
    std::string examples = "<ul class=\"examples\">";
    const size_t shown = std::min(n, static_cast<size_t>(std::max(0, page.opt().max_examples)));
    for (size_t i = 0; i < shown; ++i) {
      const json& row = *g->rows[i];
      const std::string details = AsString(Member(row, "details"));
      examples += "<li>" + page.SequenceLink(row["id"].get<std::string>());
      if (!details.empty())
        examples += " <span class=\"details\">" + EscapeXml(details) + "</span>";
      examples += "</li>";
    }
    if (n > shown)
      examples += "<li class=\"more\">… and " + std::to_string(n - shown) + " more</li>";
    examples += "</ul>";
    h += "<tr class=\"" + std::string(decision == "fail" ? "fail" : "drop") + "\" data-key=\"" +
         EscapeXml(stage + "/" + reason) + "\">" + Td(EscapeXml(decision)) + Td(EscapeXml(stage)) +
         Td("<code>" + EscapeXml(reason) + "</code>") + CountCell(static_cast<int64_t>(n)) +
         Td(Percent(static_cast<double>(n), rejected), "num") +
         Td(Percent(static_cast<double>(n), total), "num") + Td(examples) + "</tr>\n";
  }
  return h + "</table>\n</section>\n";
}

}  // namespace ikeer::curation
