#include "curation/html_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <system_error>
#include <tuple>

#include "curation/report_inputs.h"
#include "curation/report_sequence_plots.h"
#include "curation/report_statistics.h"
#include "curation/run_layout.h"
#include "curation/svg_chart.h"
#include "curation/view/view_data.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "retarget/robot_description.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Page pieces

// Reason colours: the same reason name gets the same colour in every stage's bar.
const char* const kKeptFill = "#4c9a2a";
const char* const kTrimFill = "#9fd3c7";  // cut into pieces (trim policy): not lost
const char* const kDropFills[] = {"#f39c12", "#e67e22", "#d4ac0d", "#af7ac5",
                                  "#5dade2", "#a04000", "#f5b041", "#7d3c98"};
const char* const kFailFills[] = {"#c0392b", "#922b21", "#e74c3c", "#641e16"};

std::string Percent(double part, double whole) {
  if (!(whole > 0)) return "–";
  return FormatFixed(100.0 * part / whole, 1) + "%";
}

// Percent-encodes a relative URL path, keeping '/' as the separator.
std::string UrlPath(const std::string& path) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : path) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

std::string Td(const std::string& html, const std::string& cls = "") {
  return cls.empty() ? "<td>" + html + "</td>" : "<td class=\"" + cls + "\">" + html + "</td>";
}
std::string Num(int64_t v) { return Td(std::to_string(v), "num"); }

std::string NaText(int64_t n) { return "n/a: " + std::to_string(n); }

const char* const kNaExplanation =
    "NaN: the metric is not defined for the sequence (e.g. skating when the feet are never in "
    "contact); counted apart, never as 0";

class Page {
 public:
  Page(const ReportInputs& in, const ReportOptions& opt, const fs::path& page_dir)
      : in_(in), opt_(opt) {
    std::error_code ec;
    fs::path out = fs::weakly_canonical(fs::absolute(in.out_dir), ec);
    if (ec) out = fs::absolute(in.out_dir).lexically_normal();
    fs::path dir = fs::weakly_canonical(fs::absolute(page_dir), ec);
    if (ec) dir = fs::absolute(page_dir).lexically_normal();
    fs::path rel = (out / "reports").lexically_relative(dir);
    reports_href_ =
        UrlPath(rel.empty() ? (out / "reports").generic_string() : rel.generic_string());
    stats_path_ = (in.out_dir / "stats.json").string();
    // The viewer page, when there is one: every kept sequence links to its first sample there.
    const fs::path view = opt.view_page.empty() ? in.out_dir / "view.html" : opt.view_page;
    if (fs::is_regular_file(view, ec)) {
      fs::path v = fs::weakly_canonical(fs::absolute(view), ec);
      if (ec) v = fs::absolute(view).lexically_normal();
      const fs::path rel_view = v.lexically_relative(dir);
      view_href_ = UrlPath(rel_view.empty() ? v.generic_string() : rel_view.generic_string());
      for (const auto& [row, sample] : view::ManifestSamples(in.manifest)) {
        first_sample_.emplace((*row)["id"].get<std::string>(),
                              sample->value("key", (*row)["id"].get<std::string>()));
      }
    }
  }

  std::string Render() {
    CheckSections();
    metrics_ = CollectMetrics(in_);
    const std::string sequences = Sequences();
    std::string body;
    body += Header();
    body += Funnel();
    body += Reasons();
    body += sequences;
    body += Metrics();
    body += Worst();
    body += Workspace();
    for (const ReportSection& s : opt_.extra_sections) {
      body += "<section id=\"" + s.id + "\" class=\"extra\"><h2>" + EscapeXml(s.title) + "</h2>\n" +
              s.html + "\n</section>\n";
    }
    body +=
        "<footer>Written by ikeer " + EscapeXml(IKEER_VERSION) +
        " (<code>ikeer report</code>) from run.json, stats.json, manifest.jsonl and "
        "rejected.jsonl" +
        std::string(HasWorkspace() ? " (and workspace/ from <code>ikeer workspace</code>)" : "") +
        " of this run folder.</footer>\n";

    const std::string job = AsString(Member(in_.run, "job_name"));
    std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
    page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
    page += "<title>ikeer report: " + EscapeXml(job) + "</title>\n";
    page += Css();
    page += "</head>\n<body>\n" + body + "</body>\n</html>\n";
    return page;
  }

 private:
  std::string Where(const std::string& key) const { return stats_path_ + ": " + key; }

  void CheckSections() const {
    std::set<std::string> ids = {"summary", "funnel",    "reasons",  "metrics",
                                 "worst",   "workspace", "sequences"};
    for (const ReportSection& s : opt_.extra_sections) {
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

  // A link to the sequence's report when the run wrote one (job output.reports may be off).
  std::string SequenceLink(const std::string& id) const {
    std::error_code ec;
    const bool has_report = id.find('\0') == std::string::npos &&
                            fs::is_regular_file(in_.out_dir / "reports" / (id + ".json"), ec);
    if (!has_report) {
      return "<span class=\"id\" title=\"no report file\">" + EscapeXml(id) + "</span>";
    }
    return "<a class=\"id\" href=\"" + EscapeXml(reports_href_ + "/" + UrlPath(id + ".json")) +
           "\">" + EscapeXml(id) + "</a>" + ViewLink(id);
  }

  // "▶" to the sequence's first sample in the viewer page ("" without a page or a sample).
  std::string ViewLink(const std::string& id) const {
    auto it = first_sample_.find(id);
    if (it == first_sample_.end()) return "";
    return " <a class=\"view\" title=\"play in the viewer\" href=\"" +
           EscapeXml(SampleHref(it->second)) + "\">&#9654;</a>";
  }
  std::string SampleHref(const std::string& key) const {
    return view_href_ + "#sample=" + UrlPath(key);
  }

  // Per-sample time plots when the run has few samples (ReportOptions::sequence_plots_max);
  // sets plots_shown_ so Metrics() lists values instead of drawing one-bar histograms.
  std::string Sequences() {
    const auto samples = view::ManifestSamples(in_.manifest);
    if (samples.empty() || static_cast<int>(samples.size()) > opt_.sequence_plots_max) return "";
    std::string h = "<section id=\"sequences\"><h2>Sequences over time</h2>\n";
    std::shared_ptr<const retarget::RobotDescription> robot = opt_.robot;
    if (!robot) {
      // A run without a robot (human-only jobs) has nothing to plot: no section.
      const std::string yaml = AsString(Member(Member(in_.run, "config"), "robot"));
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
        const view::ViewSample s = view::LoadViewSample(in_.out_dir, *row, *sample, *robot, frames);
        h += "<figure class=\"sequence\">" +
             SequenceTimePlotSvg(s, view_href_.empty() ? "" : SampleHref(s.key)) + "</figure>\n";
        plots_shown_ = true;
      } catch (const Error& e) {
        h += "<p class=\"na\">" + EscapeXml(sample->value("key", "")) + ": " + EscapeXml(e.what()) +
             "</p>\n";
      }
    }
    return h + "</div>\n</section>\n";
  }

  std::string Header() const {
    const json& run = in_.run;
    const json& seq = Member(in_.stats, "sequences");
    const int64_t kept = AsCount(Member(seq, "kept"), Where("sequences.kept"));
    const int64_t dropped = AsCount(Member(seq, "dropped"), Where("sequences.dropped"));
    const int64_t failed = AsCount(Member(seq, "failed"), Where("sequences.failed"));
    const int64_t pending = AsCount(Member(seq, "pending"), Where("sequences.pending"));
    int64_t total = AsCount(Member(seq, "total"), Where("sequences.total"));
    if (Member(seq, "total").is_null()) total = kept + dropped + failed + pending;
    const json& frames = Member(in_.stats, "frames");
    const double hours = AsNumber(Member(in_.stats, "kept_hours"), Where("kept_hours"));
    const std::string job = AsString(Member(run, "job_name"));
    const std::string config_hash = AsString(Member(run, "config_hash"));
    const std::string robot_hash = AsString(Member(run, "robot_hash"));

    std::string h = "<header id=\"summary\">\n<h1>ikeer run report: " + EscapeXml(job) + "</h1>\n";
    h += IncompleteBanner(pending);
    h += "<table class=\"kv\" id=\"run-info\">";
    auto kv = [&h](const std::string& k, const std::string& v_html) {
      h += "<tr><th>" + EscapeXml(k) + "</th><td>" + v_html + "</td></tr>";
    };
    kv("job", EscapeXml(job));
    kv("job file", "<code>" + EscapeXml(AsString(Member(run, "job_file"))) + "</code>");
    kv("config hash", "<code title=\"" + EscapeXml(config_hash) + "\">" +
                          EscapeXml(config_hash.substr(0, 12)) + "</code>");
    kv("robot hash", "<code title=\"" + EscapeXml(robot_hash) + "\">" +
                         EscapeXml(robot_hash.substr(0, 12)) + "</code>");
    kv("ikeer version", EscapeXml(AsString(Member(run, "ikeer_version"))));
    kv("tasks", EscapeXml(AsString(Member(run, "num_tasks"))));
    h += "</table>\n";

    h += "<table class=\"totals\" id=\"totals\"><tr>";
    const std::vector<std::pair<std::string, std::string>> cells = {
        {"total", std::to_string(total)},
        {"kept", std::to_string(kept)},
        {"dropped", std::to_string(dropped)},
        {"failed", std::to_string(failed)},
        {"pending", std::to_string(pending)},
        {"hours kept", FormatFixed(hours, 3) + " h (" + FormatFixed(hours * 60.0, 1) + " min)"},
        {"samples", std::to_string(AsCount(Member(in_.stats, "samples"), Where("samples")))},
        {"frames in", std::to_string(AsCount(Member(frames, "in"), Where("frames.in")))},
        {"frames kept", std::to_string(AsCount(Member(frames, "kept"), Where("frames.kept")))},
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
    if (!view_href_.empty()) h += ", and &#9654; plays the sequence in the viewer page";
    h += ".</p>\n";

    h += "<nav><a href=\"#funnel\">Stage funnel</a> · <a href=\"#reasons\">Drop and fail "
         "reasons</a> · <a href=\"#metrics\">Metric distributions</a> · <a href=\"#worst\">Worst "
         "sequences</a>";
    if (plots_shown_) h += " · <a href=\"#sequences\">Sequences over time</a>";
    if (HasWorkspace()) h += " · <a href=\"#workspace\">Workspace</a>";
    for (const ReportSection& s : opt_.extra_sections) {
      h += " · <a href=\"#" + s.id + "\">" + EscapeXml(s.title) + "</a>";
    }
    h += "</nav>\n";

    if (run.contains("config")) {
      h += "<details><summary>Job configuration (run.json)</summary><pre>" +
           EscapeXml(run["config"].dump(2)) + "</pre></details>\n";
    }
    h += "</header>\n";
    return h;
  }

  std::string IncompleteBanner(int64_t pending) const {
    const json& complete = Member(in_.stats, "complete");
    if (!complete.is_boolean() || complete.get<bool>()) return "";
    std::string tasks;
    const json& incomplete = Member(in_.stats, "incomplete_tasks");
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

  std::string Funnel() const {
    const json& stages = Member(in_.stats, "stages");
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
      const int64_t in = AsCount(Member(s, "in"), Where(w + ".in"));
      const int64_t kept = AsCount(Member(s, "kept"), Where(w + ".kept"));
      const int64_t failed = AsCount(Member(s, "failed"), Where(w + ".failed"));
      const double seconds = AsNumber(Member(s, "seconds"), Where(w + ".seconds"));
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
        if (!obj.is_object()) throw Error(Where(w + "." + key) + ": expected {reason: count}");
        for (const auto& [reason, count_json] : obj.items()) {
          const int64_t n = AsCount(count_json, Where(w + "." + key + "." + reason));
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
          const int64_t n = AsCount(count_json, Where(w + ".trimmed." + reason));
          bar.segments.push_back(
              {static_cast<double>(n), kTrimFill,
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

      table +=
          "<tr data-stage=\"" + EscapeXml(name) + "\">" + Td(EscapeXml(name)) + Num(in) +
          Num(kept) + Num(dropped) +
          Td(drop_list.empty() ? "" : "<ul class=\"reasons\">" + drop_list + "</ul>") +
          (any_trim ? Td(trim_list.empty() ? "" : "<ul class=\"reasons\">" + trim_list + "</ul>")
                    : std::string()) +
          Num(failed) +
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
         (any_trim ? TrimSummary() : std::string()) + "</p>\n";
    h += "<div class=\"chart\">" + StackedBarChart(bars, max_in) + "</div>\n" + table;
    return h + "</section>\n";
  }

  // One sentence on what the trim policy did (stats.json `trim`), after the funnel's legend.
  std::string TrimSummary() const {
    const json& t = Member(in_.stats, "trim");
    std::string h = " <span class=\"swatch\" style=\"background:" + std::string(kTrimFill) +
                    "\"></span>cut into pieces (trim policy): the stage dropped the bad frames and "
                    "each clean piece went on as its own unit.";
    if (!t.is_object()) return h;
    const json& pieces = Member(t, "pieces");
    h += " " + std::to_string(AsCount(Member(t, "sequences"), Where("trim.sequences"))) +
         " sequence(s) cut, " +
         FormatFixed(AsNumber(Member(t, "seconds_cut"), Where("trim.seconds_cut")), 1) +
         " s removed; pieces kept " +
         std::to_string(AsCount(Member(pieces, "kept"), Where("trim.pieces.kept"))) + ", dropped " +
         std::to_string(AsCount(Member(pieces, "dropped"), Where("trim.pieces.dropped"))) +
         ", failed " +
         std::to_string(AsCount(Member(pieces, "failed"), Where("trim.pieces.failed"))) + ".";
    return h;
  }

  std::string Reasons() const {
    struct Group {
      std::vector<const json*> rows;
    };
    // (decision, stage, reason) -> rows, in file order (sorted by id by the merge).
    std::map<std::tuple<std::string, std::string, std::string>, Group> groups;
    std::map<std::string, int64_t> listed;  // "stage/reason" -> rows in rejected.jsonl
    for (const json& row : in_.rejected) {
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

    const json& seq = Member(in_.stats, "sequences");
    const double total =
        static_cast<double>(AsCount(Member(seq, "total"), Where("sequences.total")));
    const double rejected = static_cast<double>(in_.rejected.size());
    std::string h = "<section id=\"reasons\"><h2>Drop and fail reasons</h2>\n";
    h += Consistency(listed);
    if (order.empty()) return h + "<p>No sequence was dropped or failed.</p></section>\n";
    h += "<table id=\"reasons-table\"><tr><th>decision</th><th>stage</th><th>reason</th>"
         "<th>count</th><th>share of rejected</th><th>share of all</th><th>examples (up to " +
         std::to_string(std::max(0, opt_.max_examples)) + ")</th></tr>\n";
    for (const auto& [key, g] : order) {
      const auto& [decision, stage, reason] = *key;
      const size_t n = g->rows.size();
      std::string examples = "<ul class=\"examples\">";
      const size_t shown = std::min(n, static_cast<size_t>(std::max(0, opt_.max_examples)));
      for (size_t i = 0; i < shown; ++i) {
        const json& row = *g->rows[i];
        const std::string details = AsString(Member(row, "details"));
        examples += "<li>" + SequenceLink(row["id"].get<std::string>());
        if (!details.empty())
          examples += " <span class=\"details\">" + EscapeXml(details) + "</span>";
        examples += "</li>";
      }
      if (n > shown)
        examples += "<li class=\"more\">… and " + std::to_string(n - shown) + " more</li>";
      examples += "</ul>";
      h += "<tr class=\"" + std::string(decision == "fail" ? "fail" : "drop") + "\" data-key=\"" +
           EscapeXml(stage + "/" + reason) + "\">" + Td(EscapeXml(decision)) +
           Td(EscapeXml(stage)) + Td("<code>" + EscapeXml(reason) + "</code>") +
           Num(static_cast<int64_t>(n)) + Td(Percent(static_cast<double>(n), rejected), "num") +
           Td(Percent(static_cast<double>(n), total), "num") + Td(examples) + "</tr>\n";
    }
    return h + "</table>\n</section>\n";
  }

  // stats.json and rejected.jsonl are written together by the merge; when they disagree the
  // folder was edited or is mid-merge, and a person should not trust either number blindly.
  std::string Consistency(const std::map<std::string, int64_t>& listed) const {
    const json& counted = Member(in_.stats, "drop_reasons");
    if (!counted.is_object()) return "";
    std::map<std::string, std::pair<int64_t, int64_t>> both;  // key -> (stats, rows)
    for (const auto& [key, n] : counted.items()) {
      both[key].first = AsCount(n, Where("drop_reasons." + key));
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

  std::string Metrics() const {
    std::string h = "<section id=\"metrics\"><h2>Metric distributions (kept sequences)</h2>\n";
    if (metrics_.empty()) {
      return h + "<p>The kept sequences carry no numeric metrics.</p></section>\n";
    }
    h += "<div class=\"grid\">\n";
    for (size_t i = 0; i < metrics_.size(); ++i) {
      const MetricValues& m = metrics_[i];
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
        if (plots_shown_) {
          // Few samples: their values, not a histogram of one or two bars.
          h += "<table class=\"values\"><caption>" + EscapeXml(m.full()) + "</caption>";
          for (const auto& [x, id] : m.values) {
            h += "<tr><td>" + EscapeXml(id) + "</td><td class=\"num\">" +
                 EscapeXml(FormatNumber(x)) + "</td></tr>";
          }
          h += "</table>";
        } else {
          const int bins = opt_.histogram_bins > 0 ? opt_.histogram_bins : AutoBinCount(n);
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

  std::string Worst() const {
    std::string h = "<section id=\"worst\"><h2>Worst kept sequences per metric</h2>\n";
    if (metrics_.empty()) return h + "<p>No metrics to rank.</p></section>\n";
    h += "<table id=\"worst-table\"><tr><th>metric</th><th>worst is</th><th>sequences (up to " +
         std::to_string(std::max(0, opt_.worst_count)) + ")</th><th>not ranked</th></tr>\n";
    for (size_t i = 0; i < metrics_.size(); ++i) {
      const MetricValues& m = metrics_[i];
      const bool lowest = HigherIsBetter(m.metric);
      const auto ranked = WorstValues(m, opt_.worst_count);
      std::string list = "<ol class=\"worst\">";
      for (const auto* p : ranked) {
        list += "<li>" + SequenceLink(p->second) + " <span class=\"value\">" +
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

  bool HasWorkspace() const { return !in_.workspace_svg.empty() || in_.workspace.is_object(); }

  // The robot's reach vs the human's (`ikeer workspace`): the numbers of workspace.json, then
  // its picture inline.
  std::string Workspace() const {
    if (!HasWorkspace()) return "";
    const std::string where = (in_.out_dir / "workspace" / "workspace.json").string();
    std::string h = "<section id=\"workspace\"><h2>Workspace</h2>\n";
    const json& w = in_.workspace;
    if (w.is_object()) {
      const json& opt = Member(w, "options");
      const json& seqs = Member(w, "sequences");
      const int64_t n_seq = seqs.is_array() ? static_cast<int64_t>(seqs.size()) : 0;
      h += "<p>Reachability maps (OctoMap, <code>workspace/&lt;point&gt;.bt</code>) of the "
           "robot's wrists in its pelvis frame, from " +
           std::to_string(AsCount(Member(opt, "samples"), where + ": options.samples")) +
           " joint-space samples each at " +
           EscapeXml(FormatNumber(AsNumber(Member(opt, "resolution_m"), where))) +
           " m leaves, against the scaled human wrist targets of the first " +
           std::to_string(n_seq) +
           " sequence(s) of the corpus. A target is outside when no "
           "reachable leaf lies within " +
           EscapeXml(FormatNumber(AsNumber(Member(opt, "tolerance_m"), where))) + " m of it.</p>\n";
      h += "<table id=\"workspace-table\"><tr><th>wrist</th><th>robot point</th><th>frames</th>"
           "<th>outside</th><th>fraction outside</th></tr>\n";
      const json& effectors = Member(w, "effectors");
      if (effectors.is_array()) {
        for (const json& e : effectors) {
          const int64_t frames = AsCount(Member(e, "frames"), where + ": effectors[].frames");
          const int64_t outside = AsCount(Member(e, "outside"), where + ": effectors[].outside");
          h += "<tr data-keypoint=\"" + EscapeXml(AsString(Member(e, "keypoint"))) + "\">" +
               Td(EscapeXml(AsString(Member(e, "keypoint")))) +
               Td("<code>" + EscapeXml(AsString(Member(e, "point"))) + "</code>") + Num(frames) +
               Num(outside) + Td(Percent(static_cast<double>(outside), frames), "num") + "</tr>\n";
        }
      }
      const int64_t frames = AsCount(Member(w, "frames"), where + ": frames");
      const int64_t any = AsCount(Member(w, "frames_any_outside"), where + ": frames_any_outside");
      h += "<tr data-keypoint=\"any\"><td>any wrist</td><td></td>" + Num(frames) + Num(any) +
           Td(Percent(static_cast<double>(any), frames), "num") + "</tr>\n</table>\n";
    }
    if (!in_.workspace_svg.empty()) {
      h += "<figure class=\"workspace\">" + in_.workspace_svg +
           "<figcaption>Green: the robot's reachable wrist positions projected on the side and "
           "front planes (darker: more reachable leaves along the line of sight). Dots: the "
           "scaled human wrist targets, red when outside the map.</figcaption></figure>\n";
    }
    return h + "</section>\n";
  }

  static std::string Css() {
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

  const ReportInputs& in_;
  const ReportOptions& opt_;
  std::string reports_href_;
  std::string stats_path_;
  std::string view_href_;                            // "" = no viewer page
  std::map<std::string, std::string> first_sample_;  // sequence id -> its first sample's key
  bool plots_shown_ = false;
  std::vector<MetricValues> metrics_;
};

}  // namespace

std::string RenderHtmlReport(const ReportInputs& inputs, const ReportOptions& options,
                             const fs::path& page_dir) {
  return Page(inputs, options, page_dir).Render();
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
