#include "curation/svg_chart.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace ikeer::curation {
namespace {

std::string ToChars(double value, std::chars_format format, int precision) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), value, format, precision);
  return std::string(buf, result.ptr);
}

// An SVG <text> element; `text` is plain and gets escaped here.
std::string Text(double x, double y, const std::string& anchor, const std::string& text,
                 const std::string& extra = "") {
  return "<text x=\"" + FormatFixed(x, 1) + "\" y=\"" + FormatFixed(y, 1) + "\" text-anchor=\"" +
         anchor + "\"" + extra + ">" + EscapeXml(text) + "</text>";
}

std::string SvgOpen(int width, int height, const std::string& label) {
  const std::string w = std::to_string(width), h = std::to_string(height);
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h +
         "\" viewBox=\"0 0 " + w + " " + h +
         "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\" aria-label=\"" +
         EscapeXml(label) + "\">";
}

}  // namespace

std::string EscapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // XML 1.0 allows only TAB, LF and CR below 0x20 (not even as character references).
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += "\xEF\xBF\xBD";
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string FormatNumber(double value, int significant) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return ToChars(value, std::chars_format::general, std::max(1, significant));
}

std::string FormatFixed(double value, int decimals) {
  if (!std::isfinite(value)) return FormatNumber(value);
  std::string s = ToChars(value, std::chars_format::fixed, std::max(0, decimals));
  // "-0.00" reads as a different number from "0.00" to a person; it is the same one.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string StackedBarChart(const std::vector<BarRow>& rows, double max_value,
                            const BarChartStyle& style) {
  if (max_value <= 0) {
    for (const BarRow& row : rows) {
      double total = 0;
      for (const BarSegment& s : row.segments) total += std::max(0.0, s.value);
      max_value = std::max(max_value, total);
    }
  }
  const double bar_area = std::max(10, style.width - style.label_width - style.note_width);
  const int height = static_cast<int>(rows.size()) * (style.bar_height + style.gap) + style.gap;
  std::string svg = SvgOpen(style.width, height, "stacked bar chart");
  for (size_t i = 0; i < rows.size(); ++i) {
    const BarRow& row = rows[i];
    const double y = style.gap + static_cast<double>(i) * (style.bar_height + style.gap);
    const double text_y = y + style.bar_height * 0.72;
    svg += Text(style.label_width - 6, text_y, "end", row.label);
    svg += "<rect x=\"" + std::to_string(style.label_width) + "\" y=\"" + FormatFixed(y, 1) +
           "\" width=\"" + FormatFixed(bar_area, 1) + "\" height=\"" +
           std::to_string(style.bar_height) + "\" fill=\"none\" stroke=\"#cccccc\"/>";
    double x = style.label_width;
    for (const BarSegment& s : row.segments) {
      if (!(s.value > 0) || !(max_value > 0)) continue;
      const double w = s.value / max_value * bar_area;
      svg += "<rect x=\"" + FormatFixed(x, 2) + "\" y=\"" + FormatFixed(y, 1) + "\" width=\"" +
             FormatFixed(w, 2) + "\" height=\"" + std::to_string(style.bar_height) + "\" fill=\"" +
             EscapeXml(s.fill) + "\"><title>" + EscapeXml(s.tooltip) + "</title></rect>";
      x += w;
    }
    svg += Text(style.label_width + bar_area + 6, text_y, "start", row.note);
  }
  svg += "</svg>";
  return svg;
}

double Histogram::edge(int i) const {
  if (i >= bins()) return hi;
  // Evaluated like numpy.linspace (i * step + start), so edge cases bin the same way.
  return static_cast<double>(i) * ((hi - lo) / static_cast<double>(bins())) + lo;
}

Histogram MakeHistogram(const std::vector<double>& values, int bins) {
  Histogram h;
  h.counts.assign(static_cast<size_t>(std::max(1, bins)), 0);
  bool any = false;
  double lo = 0, hi = 0;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    lo = any ? std::min(lo, v) : v;
    hi = any ? std::max(hi, v) : v;
    any = true;
  }
  if (!any) {
    h.lo = 0;
    h.hi = 1;
    return h;
  }
  if (lo == hi) {
    lo -= 0.5;
    hi += 0.5;
  }
  h.lo = lo;
  h.hi = hi;
  const int n = h.bins();
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    int i = static_cast<int>(std::floor((v - lo) / (hi - lo) * n));
    i = std::clamp(i, 0, n - 1);
    // The division can round a value onto the wrong side of an edge; the edges decide.
    while (i > 0 && v < h.edge(i)) --i;
    while (i < n - 1 && v >= h.edge(i + 1)) ++i;
    ++h.counts[static_cast<size_t>(i)];
  }
  return h;
}

int AutoBinCount(size_t n) {
  const int bins = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  return std::clamp(bins, 1, 20);
}

std::string HistogramSvg(const Histogram& h, const std::string& title,
                         const HistogramStyle& style) {
  const double top = 18, bottom = 16, left = 4, right = 4;
  const double plot_w = std::max(10.0, style.width - left - right);
  const double plot_h = std::max(10.0, style.height - top - bottom);
  int64_t peak = 0;
  for (const int64_t c : h.counts) peak = std::max(peak, c);

  std::string svg = SvgOpen(style.width, style.height, "histogram of " + title);
  svg += Text(left, 12, "start", title, " font-weight=\"bold\"");
  svg += Text(left + plot_w, 12, "end", "peak " + std::to_string(peak));
  const double bar_w = plot_w / std::max(1, h.bins());
  for (int i = 0; i < h.bins(); ++i) {
    const int64_t c = h.counts[static_cast<size_t>(i)];
    const double bh = peak > 0 ? plot_h * static_cast<double>(c) / static_cast<double>(peak) : 0;
    const std::string range = "[" + FormatNumber(h.edge(i)) + ", " + FormatNumber(h.edge(i + 1)) +
                              (i + 1 == h.bins() ? "]" : ")");
    svg += "<rect class=\"bin\" data-count=\"" + std::to_string(c) + "\" x=\"" +
           FormatFixed(left + i * bar_w + 0.5, 2) + "\" y=\"" + FormatFixed(top + plot_h - bh, 2) +
           "\" width=\"" + FormatFixed(std::max(0.0, bar_w - 1.0), 2) + "\" height=\"" +
           FormatFixed(bh, 2) + "\" fill=\"#4a78b5\"><title>" +
           EscapeXml(range + ": " + std::to_string(c)) + "</title></rect>";
  }
  const std::string base_y = FormatFixed(top + plot_h + 0.5, 1);
  svg += "<line x1=\"" + FormatFixed(left, 1) + "\" y1=\"" + base_y + "\" x2=\"" +
         FormatFixed(left + plot_w, 1) + "\" y2=\"" + base_y + "\" stroke=\"#555555\"/>";
  svg += Text(left, style.height - 3, "start", FormatNumber(h.lo));
  svg += Text(left + plot_w, style.height - 3, "end", FormatNumber(h.hi));
  svg += "</svg>";
  return svg;
}

}  // namespace ikeer::curation
