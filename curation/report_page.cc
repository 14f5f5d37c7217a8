#include "curation/report_page.h"

#include <cctype>
#include <system_error>

#include "curation/svg_chart.h"
#include "curation/view/view_data.h"

namespace ikeer::curation {
namespace fs = std::filesystem;

const char* const kNaExplanation =
    "NaN: the metric is not defined for the sequence (e.g. skating when the feet are never in "
    "contact); counted apart, never as 0";

std::string Percent(double part, double whole) {
  if (!(whole > 0)) return "–";
  return FormatFixed(100.0 * part / whole, 1) + "%";
}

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

std::string Td(const std::string& html, const std::string& cls) {
  return cls.empty() ? "<td>" + html + "</td>" : "<td class=\"" + cls + "\">" + html + "</td>";
}
std::string CountCell(int64_t v) { return Td(std::to_string(v), "num"); }

std::string NaText(int64_t n) { return "n/a: " + std::to_string(n); }

ReportPage::ReportPage(const ReportInputs& in, const ReportOptions& opt, const fs::path& page_dir)
    : in_(in), opt_(opt) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(fs::absolute(in.out_dir), ec);
  if (ec) out = fs::absolute(in.out_dir).lexically_normal();
  fs::path dir = fs::weakly_canonical(fs::absolute(page_dir), ec);
  if (ec) dir = fs::absolute(page_dir).lexically_normal();
  fs::path rel = (out / "reports").lexically_relative(dir);
  reports_href_ = UrlPath(rel.empty() ? (out / "reports").generic_string() : rel.generic_string());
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

std::string ReportPage::SequenceLink(const std::string& id) const {
  std::error_code ec;
  const bool has_report = id.find('\0') == std::string::npos &&
                          fs::is_regular_file(in_.out_dir / "reports" / (id + ".json"), ec);
  if (!has_report) {
    return "<span class=\"id\" title=\"no report file\">" + EscapeXml(id) + "</span>";
  }
  return "<a class=\"id\" href=\"" + EscapeXml(reports_href_ + "/" + UrlPath(id + ".json")) +
         "\">" + EscapeXml(id) + "</a>" + ViewLink(id);
}

std::string ReportPage::ViewLink(const std::string& id) const {
  auto it = first_sample_.find(id);
  if (it == first_sample_.end()) return "";
  return " <a class=\"view\" title=\"play in the viewer\" href=\"" +
         EscapeXml(SampleHref(it->second)) + "\">&#9654;</a>";
}

std::string ReportPage::SampleHref(const std::string& key) const {
  return view_href_ + "#sample=" + UrlPath(key);
}

}  // namespace ikeer::curation
