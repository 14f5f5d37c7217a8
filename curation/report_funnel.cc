#include "curation/report_sections.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "curation/svg_chart.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

// Reason colours: the same reason name gets the same colour in every stage's bar.
const char* const kKeptFill = "#4c9a2a";
const char* const kTrimFill = "#9fd3c7";  // cut into pieces (trim policy): not lost
const char* const kDropFills[] = {"#f39c12", "#e67e22", "#d4ac0d", "#af7ac5",
                                  "#5dade2", "#a04000", "#f5b041", "#7d3c98"};
const char* const kFailFills[] = {"#c0392b", "#922b21", "#e74c3c", "#641e16"};

// One sentence on what the trim policy did (stats.json `trim`), after the funnel's legend.
std::string TrimSummary(const ReportPage& page) {
  const json& t = Member(page.in().stats, "trim");
  std::string h = " <span class=\"swatch\" style=\"background:" + std::string(kTrimFill) +
                  "\"></span>cut into pieces (trim policy): the stage dropped the bad frames and "
                  "each clean piece went on as its own unit.";
  if (!t.is_object()) return h;
  const json& pieces = Member(t, "pieces");
  h += " " + std::to_string(AsCount(Member(t, "sequences"), page.Where("trim.sequences"))) +
       " sequence(s) cut, " +
       FormatFixed(AsNumber(Member(t, "seconds_cut"), page.Where("trim.seconds_cut")), 1) +
       " s removed; pieces kept " +
       std::to_string(AsCount(Member(pieces, "kept"), page.Where("trim.pieces.kept"))) +
       ", dropped " +
       std::to_string(AsCount(Member(pieces, "dropped"), page.Where("trim.pieces.dropped"))) +
       ", failed " +
       std::to_string(AsCount(Member(pieces, "failed"), page.Where("trim.pieces.failed"))) + ".";
  return h;
}

}  // namespace

std::string FunnelSection(const ReportPage& page) {
  const json& stages = Member(page.in().stats, "stages");
  std::string h = "<section id=\"funnel\"><h2>Stage funnel</h2>\n";
  if (!stages.is_array() || stages.empty()) {
    return h + "<p>stats.json has no per-stage statistics.</p></section>\n";
  }
  std::map<std::string, std::string> drop_fill, fail_fill;
  std::vector<BarRow> bars;
  // Under the trim policy a stage may cut a sequence into pieces instead of dropping it
  // (stats: `trimmed {reason: n}` per stage); the column only exists for such runs.
  bool any_trim = false;
  for (const json& s : stages) any_trim = any_trim || Member(s, "trimmed").is_object();
  std::string table =
      "<table id=\"funnel-table\"><tr><th>stage</th><th>in</th><th>kept</th><th>dropped</th>"
      "<th>drops by reason</th>" +
      std::string(any_trim ? "<th>cut into pieces</th>" : "") +
      "<th>failed</th><th>fails by reason</th><th>time (s)</th><th>ms / sequence</th></tr>\n";
  double max_in = 0;
  for (size_t i = 0; i < stages.size(); ++i) {
    const json& s = stages[i];
    const std::string w = "stages[" + std::to_string(i) + "]";
    const std::string name = AsString(Member(s, "stage"));
    const int64_t in = AsCount(Member(s, "in"), page.Where(w + ".in"));
    const int64_t kept = AsCount(Member(s, "kept"), page.Where(w + ".kept"));
    const int64_t failed = AsCount(Member(s, "failed"), page.Where(w + ".failed"));
    const double seconds = AsNumber(Member(s, "seconds"), page.Where(w + ".seconds"));
    max_in = std::max(max_in, static_cast<double>(in));

    BarRow bar;
    bar.label = name;
    bar.note = std::to_string(in) + " → " + std::to_string(kept);
    bar.segments.push_back(
        {static_cast<double>(kept), kKeptFill, name + ": kept " + std::to_string(kept)});
    int64_t dropped = 0;
    std::string drop_list, fail_list;
    auto reasons = [&](const json& obj, const std::string& key, bool fail, int64_t* sum,
                       std::string* list) {
      if (obj.is_null()) return;
      if (!obj.is_object()) throw Error(page.Where(w + "." + key) + ": expected {reason: count}");
      for (const auto& [reason, count_json] : obj.items()) {
        const int64_t n = AsCount(count_json, page.Where(w + "." + key + "." + reason));
        if (sum) *sum += n;
        auto& fills = fail ? fail_fill : drop_fill;
        if (!fills.count(reason)) {
          const size_t next = fills.size();
          fills.emplace(reason, fail ? kFailFills[next % std::size(kFailFills)]
                                     : kDropFills[next % std::size(kDropFills)]);
        }
        bar.segments.push_back(
            {static_cast<double>(n), fills[reason],
             name + ": " + (fail ? "failed " : "dropped ") + reason + " " + std::to_string(n)});
        *list += "<li><span class=\"swatch\" style=\"background:" + fills[reason] + "\"></span>" +
                 EscapeXml(reason) + ": " + std::to_string(n) + "</li>";
      }
    };
    reasons(Member(s, "dropped"), "dropped", false, &dropped, &drop_list);
    std::string trim_list;
    const json& trimmed = Member(s, "trimmed");
    if (trimmed.is_object()) {
      for (const auto& [reason, count_json] : trimmed.items()) {
        const int64_t n = AsCount(count_json, page.Where(w + ".trimmed." + reason));
        bar.segments.push_back({static_cast<double>(n), kTrimFill,
                                name + ": cut into pieces (" + reason + ") " + std::to_string(n)});
        trim_list += "<li><span class=\"swatch\" style=\"background:" + std::string(kTrimFill) +
                     "\"></span>" + EscapeXml(reason) + ": " + std::to_string(n) + "</li>";
      }
    }
    // Fails without a reason breakdown still take their share of the bar.
    int64_t failed_listed = 0;
    reasons(Member(s, "failed_reasons"), "failed_reasons", true, &failed_listed, &fail_list);
    if (failed > failed_listed) {
      bar.segments.push_back({static_cast<double>(failed - failed_listed), kFailFills[0],
                              name + ": failed " + std::to_string(failed - failed_listed)});
    }
    bars.push_back(std::move(bar));

    table += "<tr data-stage=\"" + EscapeXml(name) + "\">" + Td(EscapeXml(name)) + CountCell(in) +
             CountCell(kept) + CountCell(dropped) +
             Td(drop_list.empty() ? "" : "<ul class=\"reasons\">" + drop_list + "</ul>") +
             (any_trim ? Td(trim_list.empty() ? "" : "<ul class=\"reasons\">" + trim_list + "</ul>")
                       : std::string()) +
             CountCell(failed) +
             Td(fail_list.empty() ? "" : "<ul class=\"reasons\">" + fail_list + "</ul>") +
             Td(FormatFixed(seconds, 2), "num") +
             Td(in > 0 ? FormatFixed(1000.0 * seconds / static_cast<double>(in), 1) : "–", "num") +
             "</tr>\n";
  }
  table += "</table>\n";
  h += "<p>Each bar is the sequences that reached the stage: <span class=\"swatch\" "
       "style=\"background:" +
       std::string(kKeptFill) +
       "\"></span>kept, then drops and fails by reason (hover for counts)." +
       (any_trim ? TrimSummary(page) : std::string()) + "</p>\n";
  h += "<div class=\"chart\">" + StackedBarChart(bars, max_in) + "</div>\n" + table;
  return h + "</section>\n";
}

}  // namespace ikeer::curation
