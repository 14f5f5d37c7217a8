// curation/html_report and curation/svg_chart: a fake run folder with hand-chosen numbers is
// rendered, then Python reads the page back independently — xml.etree for well-formedness,
// html.parser for the structure (tables, lists, links, histogram bars) and numpy.histogram /
// numpy.median over the manifest for the metric figures. The expected counts, rankings and
// links below are derived by hand from the fixture, not from the code under test.
//
// Why one file of ~670 lines: one page, and the Python reader of it (the oracle, ~170 lines)
// and the hand-numbered fake run are shared by every case.
#include "curation/html_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.h"
#include "curation/svg_chart.h"
#include "io/error.h"

namespace ikeer::curation {
namespace {

using ikeer::testing::ErrorOf;

namespace fs = std::filesystem;
using ikeer::testing::IkeerBinary;
using ikeer::testing::ReadTextFile;
using ikeer::testing::RunCommand;
using ikeer::testing::RunPython;
using ikeer::testing::ScratchDir;
using ikeer::testing::WriteTextFile;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

// The id the escaping checks use: every character HTML treats specially in text or attributes.
const char* const kNastyId = "r<&\"04";

// 10 sequences: load fails 1 (bad_npz), filter drops 3 (floating 2, too_short 1), 6 kept.
// Metrics of the kept ones (chosen so rankings are unambiguous except one tie in g_mpjpe):
//   id   human_fk.g_mpjpe  filter.skating  filter.energy_ncc  filter.contact_never
//   s01  0.031             0.10            0.71               null
//   s02  0.052             null            0.42               null
//   s03  0.012             0.25            0.88               null
//   s04  0.047             0.05            0.35               null
//   s05  0.052             0.30            0.60               null
//   s06  0.020             0.0             0.93               null
// s06 has no report file (job output.reports can be off): it must be listed, unlinked.
void WriteFakeRun(const fs::path& dir, bool complete = true) {
  fs::create_directories(dir / "reports");
  WriteTextFile(dir / "run.json", R"({"ikeer_version": "0.1.0",
    "config_hash": "abcdef0123456789abcdef0123456789", "robot_hash": "feedc0de99887766",
    "num_tasks": 2, "job_file": "configs/test.yaml", "job_name": "beat2 <test> & co",
    "config": {"stages": ["load", "human_fk", "filter"], "note": "a < b"}})");
  std::string stats = R"({
    "sequences": {"kept": 6, "dropped": 3, "failed": 1, "pending": PENDING, "total": TOTAL},
    "frames": {"in": 5000, "kept": 3000}, "samples": 7, "kept_hours": 0.05,
    "stages": [
      {"stage": "load", "in": 10, "kept": 9, "dropped": {}, "failed": 1,
       "failed_reasons": {"bad_npz": 1}, "seconds": 2.5},
      {"stage": "human_fk", "in": 9, "kept": 9, "dropped": {}, "failed": 0,
       "failed_reasons": {}, "seconds": 0.9},
      {"stage": "filter", "in": 9, "kept": 6, "dropped": {"floating": 2, "too_short": 1},
       "failed": 0, "failed_reasons": {}, "seconds": 0.45}],
    "drop_reasons": {"load/bad_npz": 1, "filter/floating": 2, "filter/too_short": 1},
    "num_tasks": 2, "complete": COMPLETE, "incomplete_tasks": INCOMPLETE})";
  auto replace = [&stats](const std::string& key, const std::string& value) {
    stats.replace(stats.find(key), key.size(), value);
  };
  replace("PENDING", complete ? "0" : "5");
  replace("TOTAL", complete ? "10" : "15");
  replace("COMPLETE", complete ? "true" : "false");
  replace("INCOMPLETE", complete ? "[]" : "[1]");
  WriteTextFile(dir / "stats.json", stats);

  std::string manifest;
  const char* rows[][5] = {
      {"s01", "0.031", "0.10", "0.71", "null"}, {"s02", "0.052", "null", "0.42", "null"},
      {"s03", "0.012", "0.25", "0.88", "null"}, {"s04", "0.047", "0.05", "0.35", "null"},
      {"s05", "0.052", "0.30", "0.60", "null"}, {"s06", "0.020", "0.0", "0.93", "null"}};
  for (const auto& r : rows) {
    const std::string id = r[0];
    manifest += std::string(R"({"id": ")") + id +
                R"(", "split": "train", "speaker": "2_scott", "frames": 500, "duration_s": 16.5,)" +
                R"( "samples": [{"key": ")" + id + R"(", "frames": 500, "frame_offset": 0,)" +
                R"( "duration_s": 16.5, "shard": "train-000-00000.tar"}], "metrics": {)" +
                R"("load": {}, "human_fk": {"g_mpjpe": )" + r[1] + R"(}, "filter": {"skating": )" +
                r[2] + R"(, "energy_ncc": )" + r[3] + R"(, "contact_never": )" + r[4] + "}}}\n";
    if (id != "s06") {
      WriteTextFile(dir / "reports" / (id + ".json"), R"({"id": ")" + id + R"(", "stages": []})");
    }
  }
  WriteTextFile(dir / "manifest.jsonl", manifest);

  // One row per line; adjacent literals keep the source within 100 columns.
  WriteTextFile(dir / "rejected.jsonl",
                R"({"id": "r01", "split": "train", "decision": "fail", "stage": "load",)"
                R"( "reason": "bad_npz", "details": "truncated npz", "frames": 0,)"
                R"( "metrics": {}})"
                "\n"
                R"({"id": "r02", "split": "train", "decision": "drop", "stage": "filter",)"
                R"( "reason": "floating", "details": "lowest point 0.31 m for 1.2 s",)"
                R"( "frames": 400, "metrics": {"filter": {"skating": null}}})"
                "\n"
                R"({"id": "r03", "split": "val", "decision": "drop", "stage": "filter",)"
                R"( "reason": "floating", "details": "lowest point 0.25 m for 2.0 s",)"
                R"( "frames": 300, "metrics": {}})"
                "\n"
                R"({"id": "r<&\"04", "split": "val", "decision": "drop", "stage": "filter",)"
                R"( "reason": "too_short",)"
                R"( "details": "12 frames < 30 & \"short\" <script>alert('x')</script>",)"
                R"( "frames": 12, "metrics": {}})"
                "\n");
  for (const char* id : {"r01", "r02", "r03", kNastyId}) {
    WriteTextFile(dir / "reports" / (std::string(id) + ".json"), "{}");
  }
}

// Reads a page back with Python only (no code under test) and summarises what a person would
// see: the tables, the worst lists, the figures (checked against numpy over manifest.jsonl),
// and every link (checked against the filesystem).
json Analyze(const fs::path& page, const fs::path& out_dir) {
  const std::string script = R"py(
import sys, os, re, json, math, urllib.parse, html.parser
import xml.etree.ElementTree as ET
import numpy as np

page, out_dir = sys.argv[1], sys.argv[2]
text = open(page, encoding="utf-8").read()
res = {"xml_error": None, "balance_errors": []}
try:
    ET.fromstring(text[text.index("<html"):])
except Exception as e:
    res["xml_error"] = str(e)

VOID = {"meta", "br", "hr", "img", "input", "link"}
class Node:
    def __init__(self, tag, attrs, parent):
        self.tag, self.attrs, self.parent, self.children = tag, dict(attrs), parent, []
    def text(self):
        return "".join(c if isinstance(c, str) else c.text() for c in self.children)
    def iter(self):
        yield self
        for c in self.children:
            if not isinstance(c, str):
                yield from c.iter()
    def find(self, tag):
        return [n for n in self.iter() if n.tag == tag]

class Builder(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.root = Node("#root", [], None)
        self.cur = self.root
    def handle_starttag(self, tag, attrs):
        n = Node(tag, attrs, self.cur)
        self.cur.children.append(n)
        if tag not in VOID:
            self.cur = n
    def handle_startendtag(self, tag, attrs):
        self.cur.children.append(Node(tag, attrs, self.cur))
    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if self.cur.tag != tag:
            res["balance_errors"].append("</%s> closes <%s>" % (tag, self.cur.tag))
            return
        self.cur = self.cur.parent
    def handle_data(self, d):
        self.cur.children.append(d)

b = Builder()
b.feed(text)
b.close()
if b.cur is not b.root:
    res["balance_errors"].append("unclosed <%s>" % b.cur.tag)
root = b.root
norm = lambda s: " ".join(s.split())

ids = [n.attrs["id"] for n in root.iter() if "id" in n.attrs]
res["duplicate_ids"] = sorted({i for i in ids if ids.count(i) > 1})
res["sections"] = [n.attrs.get("id") for n in root.find("section")]
res["banners"] = [n.attrs["id"] for n in root.iter()
                  if "banner" in n.attrs.get("class", "") and "id" in n.attrs]
res["banner_text"] = {n.attrs["id"]: norm(n.text()) for n in root.iter()
                      if "banner" in n.attrs.get("class", "") and "id" in n.attrs}
res["title"] = norm(root.find("title")[0].text())
res["h1"] = norm(root.find("h1")[0].text())
res["tag_counts"] = {t: len(root.find(t)) for t in ("svg", "table", "figure", "a", "script")}

tables = {}
for t in root.find("table"):
    if "id" not in t.attrs:
        continue
    rows = {}
    for tr in t.find("tr"):
        key = tr.attrs.get("data-stage") or tr.attrs.get("data-key") or tr.attrs.get("data-metric")
        cells = [c for c in tr.children if not isinstance(c, str) and c.tag in ("td", "th")]
        if key is None and all(c.tag == "th" for c in cells):
            key = "#header"
        if key is None:
            key = "#row%d" % len(rows)
        rows[key] = [norm(c.text()) for c in cells]
    tables[t.attrs["id"]] = rows
res["tables"] = tables
res["totals"] = {td.attrs["data-key"]: norm(td.text()) for td in root.find("td")
                 if "data-key" in td.attrs}

def entries(node):
    out = []
    for li in node.find("li"):
        link = [c for c in li.children if not isinstance(c, str) and c.tag in ("a", "span")
                and "id" in c.attrs.get("class", "").split()]
        if not link:
            continue
        spans = [c for c in li.children if not isinstance(c, str)]
        value = [c for c in spans if c.attrs.get("class") == "value"]
        details = [c for c in spans if c.attrs.get("class") == "details"]
        out.append({"id": link[0].text(), "href": link[0].attrs.get("href"),
                    "value": value[0].text() if value else None,
                    "details": details[0].text() if details else None})
    return out

res["worst"] = {tr.attrs["data-metric"]: entries(tr) for tr in root.find("tr")
                if "data-metric" in tr.attrs}
res["examples"] = {tr.attrs["data-key"]: entries(tr) for tr in root.find("tr")
                   if "data-key" in tr.attrs}

# Metric figures against numpy over the manifest (nulls excluded, as the page says).
values = {}
for line in open(os.path.join(out_dir, "manifest.jsonl"), encoding="utf-8"):
    if not line.strip():
        continue
    row = json.loads(line)
    for stage, ms in row.get("metrics", {}).items():
        for name, v in ms.items():
            values.setdefault(stage + "." + name, []).append(v)
figures = {}
for fig in root.find("figure"):
    name = fig.attrs["data-metric"]
    caption = norm("".join(n.text() for n in fig.find("figcaption")))
    counts = [int(r.attrs["data-count"]) for r in fig.find("rect") if "data-count" in r.attrs]
    vals = np.array([v for v in values.get(name, []) if v is not None], dtype=float)
    f = {"caption": caption, "counts": counts, "svg": len(fig.find("svg")), "problems": []}
    if counts and not len(vals):
        f["problems"].append("a histogram of %d bars but no numeric values" % len(counts))
    elif counts:
        expect, _ = np.histogram(vals, bins=len(counts))
        if list(expect) != counts:
            f["problems"].append("counts %s != numpy %s" % (counts, list(expect)))
        m = re.search(r"min (\S+) · median (\S+) · max (\S+)", caption)
        if not m:
            f["problems"].append("no min/median/max in caption")
        else:
            for got, want in zip(m.groups(), (vals.min(), np.median(vals), vals.max())):
                if not math.isclose(float(got), want, rel_tol=1e-3, abs_tol=1e-12):
                    f["problems"].append("caption %s != numpy %r" % (got, want))
    figures[name] = f
res["figures"] = figures

links = [a.attrs["href"] for a in root.find("a") if "href" in a.attrs]
base = os.path.dirname(os.path.abspath(page))
res["broken_links"] = [h for h in links if not h.startswith("#") and not os.path.isfile(
    os.path.join(base, urllib.parse.unquote(h)))]
res["broken_anchors"] = [h for h in links if h.startswith("#") and h[1:] not in ids]
res["resolved"] = {h: os.path.relpath(os.path.normpath(os.path.join(base, urllib.parse.unquote(h))),
                                      os.path.abspath(out_dir))
                   for h in links if not h.startswith("#")}
print(json.dumps(res))
)py";
  const auto r = RunPython(script, "'" + page.string() + "' '" + out_dir.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  try {
    return json::parse(r.output);
  } catch (const json::parse_error&) {
    ADD_FAILURE() << "analysis output is not JSON:\n" << r.output;
    return json::object();
  }
}

std::vector<std::string> Ids(const json& entries) {
  std::vector<std::string> ids;
  for (const json& e : entries) ids.push_back(e["id"].get<std::string>());
  return ids;
}

std::string ReportHref(const std::string& id) {
  std::string out = "reports/";
  for (const char c : id + ".json") {
    if (c == '<')
      out += "%3C";
    else if (c == '&')
      out += "%26";
    else if (c == '"')
      out += "%22";
    else
      out += c;
  }
  return out;
}

TEST(HtmlReportTest, PageIsWellFormedSelfContainedAndHasEverySection) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  const fs::path page = WriteHtmlReport(dir.path());
  EXPECT_EQ(page, dir.path() / "report.html");
  ASSERT_TRUE(fs::exists(page));
  const json a = Analyze(page, dir.path());
  EXPECT_TRUE(a["xml_error"].is_null()) << a["xml_error"];
  EXPECT_EQ(a["balance_errors"], json::array());
  EXPECT_EQ(a["duplicate_ids"], json::array());
  EXPECT_EQ(a["broken_links"], json::array());
  EXPECT_EQ(a["broken_anchors"], json::array());
  EXPECT_EQ(a["sections"], json({"funnel", "reasons", "metrics", "worst"}));
  EXPECT_EQ(a["banners"], json::array());  // complete run, consistent counts
  EXPECT_EQ(a["tag_counts"]["script"], 0);
  EXPECT_EQ(a["h1"], "ikeer run report: beat2 <test> & co");

  // Self-contained: nothing is fetched (no src=, no stylesheet links, no http URLs but the
  // SVG namespace name, which is an identifier, not a request).
  const std::string text = ReadTextFile(page);
  EXPECT_THAT(text, Not(HasSubstr("src=")));
  EXPECT_THAT(text, Not(HasSubstr("<link")));
  EXPECT_THAT(text, Not(HasSubstr("@import")));
  std::string without_ns = text;
  for (size_t p; (p = without_ns.find("http://www.w3.org/2000/svg")) != std::string::npos;) {
    without_ns.erase(p, 26);
  }
  EXPECT_THAT(without_ns, Not(HasSubstr("http")));

  // Header: short config hash and the totals as written in stats.json.
  EXPECT_THAT(text, HasSubstr(">abcdef012345</code>"));
  const json& totals = a["totals"];
  EXPECT_EQ(totals["total"], "10");
  EXPECT_EQ(totals["kept"], "6");
  EXPECT_EQ(totals["dropped"], "3");
  EXPECT_EQ(totals["failed"], "1");
  EXPECT_EQ(totals["pending"], "0");
  EXPECT_EQ(totals["samples"], "7");
  EXPECT_EQ(totals["hours kept"], "0.050 h (3.0 min)");
  EXPECT_THAT(text,
              HasSubstr("name contains \"ncc\", \"align\" or \"diversity\" (higher is better)"));
}

TEST(HtmlReportTest, FunnelAndReasonsShowTheCountsOfTheRun) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  const json a = Analyze(WriteHtmlReport(dir.path()), dir.path());
  const json& funnel = a["tables"]["funnel-table"];
  // stage, in, kept, dropped, drops by reason, failed, fails by reason, time (s), ms / seq.
  EXPECT_EQ(funnel["load"], json({"load", "10", "9", "0", "", "1", "bad_npz: 1", "2.50", "250.0"}));
  EXPECT_EQ(funnel["human_fk"], json({"human_fk", "9", "9", "0", "", "0", "", "0.90", "100.0"}));
  EXPECT_EQ(funnel["filter"],
            json({"filter", "9", "6", "3", "floating: 2too_short: 1", "0", "", "0.45", "50.0"}));

  // Reasons, most frequent first; share of the 4 rejected and of all 10 sequences.
  const json& reasons = a["tables"]["reasons-table"];
  ASSERT_TRUE(reasons.contains("filter/floating")) << reasons.dump(1);
  const json& floating = reasons["filter/floating"];
  EXPECT_EQ(floating[0], "drop");
  EXPECT_EQ(floating[3], "2");
  EXPECT_EQ(floating[4], "50.0%");
  EXPECT_EQ(floating[5], "20.0%");
  EXPECT_EQ(reasons["load/bad_npz"][0], "fail");
  EXPECT_EQ(reasons["load/bad_npz"][5], "10.0%");
  EXPECT_EQ(Ids(a["examples"]["filter/floating"]), (std::vector<std::string>{"r02", "r03"}));
  EXPECT_EQ(a["examples"]["filter/floating"][0]["href"], "reports/r02.json");
  EXPECT_EQ(a["examples"]["filter/floating"][0]["details"], "lowest point 0.31 m for 1.2 s");

  // --max-examples caps the list and says how many more there are.
  ReportOptions one;
  one.max_examples = 1;
  one.output = dir.path() / "one.html";
  const json b = Analyze(WriteHtmlReport(dir.path(), one), dir.path());
  EXPECT_EQ(Ids(b["examples"]["filter/floating"]), std::vector<std::string>{"r02"});
  EXPECT_THAT(b["tables"]["reasons-table"]["filter/floating"][6].get<std::string>(),
              HasSubstr("and 1 more"));
}

TEST(HtmlReportTest, NullMetricsAreCountedAsNotApplicableNeverAsZero) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  const json a = Analyze(WriteHtmlReport(dir.path()), dir.path());
  const json& figures = a["figures"];
  ASSERT_EQ(figures.size(), 4u) << figures.dump(1);  // every stage.metric with numbers or nulls
  for (const auto& [name, f] : figures.items()) {
    EXPECT_EQ(f["problems"], json::array()) << name;  // numpy agrees on counts and statistics
  }
  // skating: 5 numbers and one null; the null is not in the histogram (5 values, numpy
  // checked) and the median is that of the 5 numbers (0.1), not of 6 with a 0.
  const std::string skating = figures["filter.skating"]["caption"];
  EXPECT_THAT(skating, HasSubstr("n = 5"));
  EXPECT_THAT(skating, HasSubstr("median 0.1 "));
  EXPECT_THAT(skating, HasSubstr("n/a: 1"));
  int64_t binned = 0;
  for (const json& c : figures["filter.skating"]["counts"]) binned += c.get<int64_t>();
  EXPECT_EQ(binned, 5);
  // contact_never: only nulls. No histogram, no min/median/max that could read as 0.
  const json& never = figures["filter.contact_never"];
  EXPECT_EQ(never["svg"], 0);
  EXPECT_THAT(never["caption"].get<std::string>(), HasSubstr("n = 0"));
  EXPECT_THAT(never["caption"].get<std::string>(), HasSubstr("n/a: 6"));
  EXPECT_THAT(never["caption"].get<std::string>(), Not(HasSubstr("min")));
  EXPECT_EQ(a["worst"]["filter.contact_never"], json::array());
  EXPECT_EQ(a["tables"]["worst-table"]["filter.contact_never"][3], "n/a: 6");
  // s02's null skating is never ranked (it would be "worst" if read as anything).
  EXPECT_THAT(Ids(a["worst"]["filter.skating"]), Not(::testing::Contains("s02")));
  EXPECT_EQ(a["tables"]["worst-table"]["filter.skating"][3], "n/a: 1");
}

TEST(HtmlReportTest, WorstSequencesLinkToTheRightReports) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  const json a = Analyze(WriteHtmlReport(dir.path()), dir.path());
  const json& worst = a["worst"];
  // Highest first; the tie at 0.052 goes to the smaller id.
  EXPECT_EQ(Ids(worst["human_fk.g_mpjpe"]),
            (std::vector<std::string>{"s02", "s05", "s04", "s01", "s06"}));
  EXPECT_EQ(Ids(worst["filter.skating"]),
            (std::vector<std::string>{"s05", "s03", "s01", "s04", "s06"}));
  // energy_ncc: higher is better, so the worst are the lowest.
  EXPECT_EQ(Ids(worst["filter.energy_ncc"]),
            (std::vector<std::string>{"s04", "s02", "s05", "s01", "s03"}));
  EXPECT_EQ(a["tables"]["worst-table"]["filter.energy_ncc"][1], "lowest (higher is better)");
  EXPECT_EQ(a["tables"]["worst-table"]["filter.skating"][1], "highest");
  for (const auto& [metric, list] : worst.items()) {
    for (const json& e : list) {
      const std::string id = e["id"];
      if (id == "s06") {
        EXPECT_TRUE(e["href"].is_null()) << metric << ": s06 has no report file";
      } else {
        EXPECT_EQ(e["href"], "reports/" + id + ".json") << metric;
      }
    }
  }
  EXPECT_EQ(worst["human_fk.g_mpjpe"][0]["value"], "0.052");
  EXPECT_EQ(worst["filter.skating"][4]["value"], "0");  // a real 0 is a value, shown as such
}

TEST(HtmlReportTest, EscapesIdsDetailsAndNames) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  const fs::path page = WriteHtmlReport(dir.path());
  const std::string text = ReadTextFile(page);
  EXPECT_THAT(text, Not(HasSubstr(kNastyId)));
  EXPECT_THAT(text, Not(HasSubstr("<script")));
  EXPECT_THAT(text, Not(HasSubstr("<test>")));
  EXPECT_THAT(text, HasSubstr("r&lt;&amp;&quot;04"));
  const json a = Analyze(page, dir.path());
  EXPECT_TRUE(a["xml_error"].is_null()) << a["xml_error"];
  EXPECT_EQ(a["tag_counts"]["script"], 0);
  const json& e = a["examples"]["filter/too_short"];
  ASSERT_EQ(e.size(), 1u) << a["examples"].dump(1);
  EXPECT_EQ(e[0]["id"], kNastyId);  // the parser reads back the original text
  EXPECT_EQ(e[0]["details"], "12 frames < 30 & \"short\" <script>alert('x')</script>");
  EXPECT_EQ(e[0]["href"], ReportHref(kNastyId));
  EXPECT_EQ(a["resolved"][ReportHref(kNastyId)], std::string("reports/") + kNastyId + ".json");
  EXPECT_EQ(a["title"], "ikeer report: beat2 <test> & co");
}

TEST(HtmlReportTest, SameInputsGiveTheSameBytesAndLinksFollowThePage) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  const std::string first = ReadTextFile(WriteHtmlReport(dir.path()));
  const std::string second = ReadTextFile(WriteHtmlReport(dir.path()));
  EXPECT_EQ(first, second);
  // The same run written again from scratch elsewhere renders identically: no paths, no clock.
  ScratchDir other("html-report");
  WriteFakeRun(other.path());
  EXPECT_EQ(ReadTextFile(WriteHtmlReport(other.path())), first);

  // A page written outside the run folder links back into it.
  fs::create_directories(other.path() / "pages" / "deep");
  ReportOptions opts;
  opts.output = other.path() / "pages" / "deep" / "r.html";
  const json a = Analyze(WriteHtmlReport(dir.path(), opts), dir.path());
  EXPECT_EQ(a["broken_links"], json::array());
  EXPECT_GE(a["resolved"].size(), 8u);
  for (const auto& [href, target] : a["resolved"].items()) {
    EXPECT_EQ(target.get<std::string>().rfind("reports/", 0), 0u) << href << " -> " << target;
  }
}

TEST(HtmlReportTest, IncompleteRunShowsABanner) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path(), /*complete=*/false);
  const json a = Analyze(WriteHtmlReport(dir.path()), dir.path());
  ASSERT_EQ(a["banners"], json({"incomplete-banner"}));
  const std::string banner = a["banner_text"]["incomplete-banner"];
  EXPECT_THAT(banner, HasSubstr("task-001"));
  EXPECT_THAT(banner, HasSubstr("5 sequence(s) pending"));
  EXPECT_EQ(a["totals"]["pending"], "5");
}

TEST(HtmlReportTest, CountsThatDisagreeWithTheListingAreFlagged) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  std::string stats = ReadTextFile(dir.path() / "stats.json");
  stats.replace(stats.find("\"filter/floating\": 2"), 20, "\"filter/floating\": 7");
  WriteTextFile(dir.path() / "stats.json", stats);
  const json a = Analyze(WriteHtmlReport(dir.path()), dir.path());
  ASSERT_EQ(a["banners"], json({"mismatch-banner"}));
  EXPECT_THAT(a["banner_text"]["mismatch-banner"].get<std::string>(),
              HasSubstr("filter/floating: stats.json 7, rejected.jsonl 2"));
}

TEST(HtmlReportTest, ExtraSectionsAreAppendedInOrderAndIdsAreChecked) {
  ScratchDir dir("html-report");
  WriteFakeRun(dir.path());
  ReportOptions opts;
  opts.extra_sections.push_back({"eval", "Evaluation <BC>", "<p>BC = 0.7724</p>"});
  opts.extra_sections.push_back({"eval-2", "More", "<table><tr><td>x</td></tr></table>"});
  const fs::path page = WriteHtmlReport(dir.path(), opts);
  const json a = Analyze(page, dir.path());
  EXPECT_EQ(a["sections"], json({"funnel", "reasons", "metrics", "worst", "eval", "eval-2"}));
  EXPECT_EQ(a["broken_anchors"], json::array());  // the navigation links them
  EXPECT_TRUE(a["xml_error"].is_null());
  const std::string text = ReadTextFile(page);
  EXPECT_THAT(text, HasSubstr("<h2>Evaluation &lt;BC&gt;</h2>\n<p>BC = 0.7724</p>"));

  for (const std::string bad : {"", "has space", "worst", "metric-0", "eval"}) {
    ReportOptions dup = opts;
    dup.extra_sections.push_back({bad, "t", ""});
    EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path(), dup); }), HasSubstr("\"" + bad + "\""))
        << bad;
  }
}

TEST(HtmlReportTest, BadInputsNameTheFileAndLine) {
  ScratchDir dir("html-report");
  EXPECT_THAT(ErrorOf([&] { LoadReportInputs(dir.path()); }),
              HasSubstr(dir.path().string() + ": not a run folder (no run.json)"));
  EXPECT_THAT(ErrorOf([&] { LoadReportInputs(dir.path() / "nope"); }), HasSubstr("nope"));

  WriteFakeRun(dir.path());
  const fs::path manifest = dir.path() / "manifest.jsonl";
  const std::string good = ReadTextFile(manifest);
  // Line 2 cut short.
  const size_t line2 = good.find('\n') + 1;
  WriteTextFile(manifest, good.substr(0, line2) + "{\"id\": \"s02\", \"metrics\": {\n" +
                              good.substr(good.find('\n', line2) + 1));
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr(manifest.string() + ":2: malformed JSON line"));
  // Blank lines are skipped but counted.
  WriteTextFile(manifest, good.substr(0, line2) + "\n[1, 2]\n");
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr(manifest.string() + ":3: expected a JSON object"));
  WriteTextFile(manifest, good);

  const fs::path rejected = dir.path() / "rejected.jsonl";
  WriteTextFile(rejected, "{\"id\": \"r01\"}\n{\"id\": \"r02\"}\n{\"reason\": \"x\"}\n");
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr(rejected.string() + ":3: row has no string \"id\""));
  WriteTextFile(rejected, "{\"id\": \"r01\", \"metrics\": {\"load\": 3}}\n");
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr(rejected.string() + ":1: metrics.load is not an object"));
  fs::remove(rejected);
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr(rejected.string() + ": cannot open"));

  WriteTextFile(dir.path() / "stats.json", "{\"sequences\": {\"kept\": \"six\"}}");
  WriteTextFile(rejected, "");
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr("stats.json: sequences.kept: expected a number"));
  WriteTextFile(dir.path() / "run.json", "{\"job_name\": ");
  EXPECT_THAT(ErrorOf([&] { WriteHtmlReport(dir.path()); }),
              HasSubstr((dir.path() / "run.json").string() + ": malformed JSON"));
}

TEST(HtmlReportTest, CommandLineWritesThePageAndReportsErrors) {
  ScratchDir dir("html-report");
  const std::string bin = IkeerBinary().string();
  auto not_run = RunCommand(bin + " report '" + dir.path().string() + "'");
  EXPECT_NE(not_run.exit_code, 0);
  EXPECT_THAT(not_run.output, HasSubstr(dir.path().string()));
  EXPECT_THAT(not_run.output, HasSubstr("not a run folder"));

  WriteFakeRun(dir.path());
  const fs::path custom = dir.path() / "custom.html";
  auto ok = RunCommand(bin + " report '" + dir.path().string() + "' --output '" + custom.string() +
                       "' --max-examples 1");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(ok.output, custom.string() + "\n");
  const json a = Analyze(custom, dir.path());
  EXPECT_EQ(Ids(a["examples"]["filter/floating"]), std::vector<std::string>{"r02"});

  auto plain = RunCommand(bin + " report '" + dir.path().string() + "'");
  EXPECT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(plain.output, (dir.path() / "report.html").string() + "\n");

  WriteTextFile(dir.path() / "rejected.jsonl", "{\"id\": \"r01\"}\nnot json\n");
  auto bad = RunCommand(bin + " report '" + dir.path().string() + "'");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr((dir.path() / "rejected.jsonl").string() + ":2:"));
}

// --- svg_chart ---

TEST(SvgChartTest, HistogramMatchesNumpy) {
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> normal(0.3, 2.0);
  std::vector<double> values;
  for (int i = 0; i < 997; ++i) values.push_back(normal(rng));
  // Values on bin edges and repeated extremes, where off-by-one binning would show.
  for (double v : {-1.0, 0.0, 1.0, 2.0, 3.0}) values.push_back(v);
  std::vector<double> edge_values = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.0};
  for (const auto& [vals, bins] : {std::make_pair(values, 17), std::make_pair(edge_values, 10),
                                   std::make_pair(std::vector<double>{2.5, 2.5, 2.5}, 4)}) {
    const Histogram h = MakeHistogram(vals, bins);
    std::string list, counts;
    for (double v : vals) list += FormatNumber(v, 17) + ",";
    for (int64_t c : h.counts) counts += std::to_string(c) + ",";
    const auto r = RunPython(
        "import sys, numpy as np\n"
        "v = [float(x) for x in sys.argv[1].split(',') if x]\n"
        "c, e = np.histogram(v, bins=int(sys.argv[2]))\n"
        "print(','.join(str(x) for x in c) + ',', repr(float(e[0])), repr(float(e[-1])))\n",
        list + " " + std::to_string(bins));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::istringstream out(r.output);
    std::string want_counts;
    double lo = 0, hi = 0;
    out >> want_counts >> lo >> hi;
    EXPECT_EQ(counts, want_counts) << "bins " << bins;
    EXPECT_DOUBLE_EQ(h.lo, lo);
    EXPECT_DOUBLE_EQ(h.hi, hi);
  }
}

TEST(SvgChartTest, EscapingFormattingAndDirections) {
  EXPECT_EQ(EscapeXml("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  EXPECT_EQ(EscapeXml(std::string("x\x01y\tz", 5)), "x\xEF\xBF\xBDy\tz");
  EXPECT_EQ(EscapeXml("é → ok"), "é → ok");  // UTF-8 passes through
  EXPECT_EQ(FormatNumber(0.0123456), "0.01235");
  EXPECT_EQ(FormatNumber(1234567.0), "1.235e+06");
  EXPECT_EQ(FormatNumber(0.0), "0");
  EXPECT_EQ(FormatNumber(std::nan("")), "NaN");
  EXPECT_EQ(FormatFixed(-0.0001, 2), "0.00");
  EXPECT_EQ(FormatFixed(2.5, 2), "2.50");
  EXPECT_EQ(AutoBinCount(0), 1);
  EXPECT_EQ(AutoBinCount(10), 4);
  EXPECT_EQ(AutoBinCount(100000), 20);
  EXPECT_TRUE(HigherIsBetter("energy_ncc"));
  EXPECT_TRUE(HigherIsBetter("beat_Align"));
  EXPECT_TRUE(HigherIsBetter("l1_diversity"));
  EXPECT_FALSE(HigherIsBetter("g_mpjpe"));
  EXPECT_FALSE(HigherIsBetter("skating"));
  // A bar chart with no rows or zero totals still is one closed <svg> element.
  const std::string empty = StackedBarChart({}, 0);
  EXPECT_EQ(empty.rfind("<svg", 0), 0u);
  EXPECT_EQ(empty.substr(empty.size() - 6), "</svg>");
}

}  // namespace
}  // namespace ikeer::curation
