// Tiny inline-SVG charts for the run report: a horizontal stacked bar chart (the stage funnel)
// and an equal-width histogram (metric distributions), plus the text escaping and number
// formatting they share with the HTML around them.
//
// Every function is a pure function of its arguments (no locale, no clock), so a report built
// from the same inputs is the same bytes. The SVG is well-formed XML with colours given as
// attributes: it renders the same inline in HTML or saved on its own, and needs no scripts.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ikeer::curation {

// Escapes text for HTML/SVG text content and (double- or single-quoted) attribute values:
// & < > " ' become entities; control characters XML forbids become U+FFFD, so the output
// stays well-formed whatever a sequence id or a stage's details contain.
std::string EscapeXml(std::string_view text);

// Locale-independent rendering with `significant` significant digits, like printf's "%.4g"
// (0.01234, 1234, 1.235e+06); "NaN", "inf", "-inf" for non-finite values.
std::string FormatNumber(double value, int significant = 4);

// Fixed-point, locale-independent ("12.50"): SVG coordinates and percentages.
std::string FormatFixed(double value, int decimals);

// --- Stacked horizontal bars ---

struct BarSegment {
  double value = 0;
  std::string fill;     // an SVG colour, e.g. "#4c9a2a"
  std::string tooltip;  // plain text, shown on hover (an SVG <title>)
};

struct BarRow {
  std::string label;  // plain text left of the bar
  std::vector<BarSegment> segments;
  std::string note;  // plain text right of the bar, e.g. "120 → 97"
};

struct BarChartStyle {
  int width = 760;
  int label_width = 150;
  int note_width = 150;
  int bar_height = 18;
  int gap = 8;
};

// One row per entry; segment lengths are value / max_value of the bar area (max_value <= 0
// means "the largest row total"). Rows with nothing in them draw an empty outline.
std::string StackedBarChart(const std::vector<BarRow>& rows, double max_value,
                            const BarChartStyle& style = {});

// --- Histograms ---

struct Histogram {
  double lo = 0;  // left edge of the first bin
  double hi = 0;  // right edge of the last bin
  std::vector<int64_t> counts;

  int bins() const { return static_cast<int>(counts.size()); }
  double edge(int i) const;  // i in [0, bins()]; edge(bins()) == hi exactly
};

// Equal-width bins over [min, max] of `values` (non-finite values are ignored); every bin is
// [edge(i), edge(i+1)) except the last, which is closed. When all values are equal the range
// is widened to [v - 0.5, v + 0.5]. The same conventions as numpy.histogram(values, bins), so
// numpy can check it. `bins` < 1 is treated as 1; an empty input gives all-zero counts.
Histogram MakeHistogram(const std::vector<double>& values, int bins);

// The default bin count for n values: ceil(sqrt(n)) clamped to [1, 20] (small samples get few,
// readable bins; large ones stop at a size a small chart can show).
int AutoBinCount(size_t n);

struct HistogramStyle {
  int width = 300;
  int height = 120;
};

// A small bar histogram with `title` on top, the range under the axis and the largest count at
// the top left. Each bar carries a tooltip "[a, b): n" and the attribute data-count="n".
std::string HistogramSvg(const Histogram& h, const std::string& title,
                         const HistogramStyle& style = {});

}  // namespace ikeer::curation
