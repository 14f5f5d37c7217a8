#include "curation/report_sequence_plots.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "curation/svg_chart.h"

namespace ikeer::curation {
namespace {

constexpr int kWidth = 560;
constexpr int kLeft = 44;
constexpr int kRight = 8;
constexpr int kPanel = 70;  // height of a line panel
constexpr int kStrip = 18;  // height of the source strip

std::string F(double x) { return FormatFixed(x, 1); }

const view::ViewSeries* Find(const view::ViewSample& s, const std::string& id) {
  for (const view::ViewSeries& v : s.series) {
    if (v.id == id) return &v;
  }
  return nullptr;
}

std::vector<double> ZNormalised(const std::vector<float>& v) {
  double sum = 0, sq = 0;
  int n = 0;
  for (const float x : v) {
    if (std::isfinite(x)) sum += x, ++n;
  }
  const double mean = n ? sum / n : 0;
  for (const float x : v) {
    if (std::isfinite(x)) sq += (x - mean) * (x - mean);
  }
  const double sd = n && sq > 0 ? std::sqrt(sq / n) : 1;
  std::vector<double> out;
  for (const float x : v) out.push_back((x - mean) / sd);
  return out;
}

// A polyline of `v` over frames, in the panel [y0, y0 + kPanel], values [lo, hi].
std::string Line(const std::vector<double>& v, int y0, double lo, double hi,
                 const std::string& colour, const std::string& cls) {
  const int T = static_cast<int>(v.size());
  const double plot_w = kWidth - kLeft - kRight;
  std::string points;
  // At most ~2 points per pixel: the plot stays small for long sequences.
  const int step = std::max(1, T / static_cast<int>(2 * plot_w));
  for (int t = 0; t < T; t += step) {
    if (!std::isfinite(v[t])) continue;
    const double x = kLeft + plot_w * t / std::max(1, T - 1);
    const double c = std::clamp(v[t], lo, hi);
    const double y = y0 + kPanel - (c - lo) / (hi - lo) * kPanel;
    points += (points.empty() ? "" : " ") + F(x) + "," + F(y);
  }
  return "<polyline class=\"" + cls + "\" fill=\"none\" stroke=\"" + colour +
         "\" stroke-width=\"1\" points=\"" + points + "\"/>\n";
}

std::string Label(int x, int y, const std::string& text, const std::string& colour = "#444444",
                  const std::string& anchor = "start") {
  return "<text x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\" fill=\"" + colour +
         "\" text-anchor=\"" + anchor + "\">" + EscapeXml(text) + "</text>";
}

}  // namespace

std::string SequenceTimePlotSvg(const view::ViewSample& s, const std::string& view_href) {
  const int T = s.frames;
  const double plot_w = kWidth - kLeft - kRight;
  const int top = 22;
  const int y_energy = top;
  const int y_feet = y_energy + kPanel + 16;
  const int y_strip = y_feet + kPanel + 18;
  const int height = y_strip + kStrip + 20;
  std::string o = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"ikeer-sequence\" width=\"" +
                  std::to_string(kWidth) + "\" height=\"" + std::to_string(height) +
                  "\" viewBox=\"0 0 " + std::to_string(kWidth) + " " + std::to_string(height) +
                  "\" font-family=\"sans-serif\" font-size=\"10\" data-key=\"" + EscapeXml(s.key) +
                  "\">\n";
  std::string title =
      s.key + " · " + std::to_string(T) + " frames · " + FormatFixed(s.duration_s, 1) + " s";
  if (s.source_frames != T) {
    title += " · frames " + std::to_string(s.frame_offset) + "–" +
             std::to_string(s.frame_offset + T) + " of " + std::to_string(s.source_frames);
  }
  if (view_href.empty()) {
    o += Label(4, 13, title, "#222222");
  } else {
    o += "<a href=\"" + EscapeXml(view_href) + "\">" + Label(4, 13, title + " ▶ view", "#1f5fa8") +
         "</a>";
  }
  o += "\n";
  auto frame_x = [&](double t) { return kLeft + plot_w * t / std::max(1, T - 1); };

  // E_m vs E_a.
  o += "<rect x=\"" + std::to_string(kLeft) + "\" y=\"" + std::to_string(y_energy) + "\" width=\"" +
       F(plot_w) + "\" height=\"" + std::to_string(kPanel) +
       "\" fill=\"#fafafa\" stroke=\"#dddddd\"/>\n";
  const view::ViewSeries* em = Find(s, "energy_motion");
  const view::ViewSeries* ea = Find(s, "energy_audio");
  if (ea) o += Line(ZNormalised(ea->values), y_energy, -3, 3, "#e8833a", "energy-audio");
  if (em) o += Line(ZNormalised(em->values), y_energy, -3, 3, "#1f5fa8", "energy-motion");
  o += Label(4, y_energy + 12, "E_m", "#1f5fa8") +
       Label(4, y_energy + 24, ea ? "E_a" : "no audio", "#e8833a") +
       Label(4, y_energy + kPanel, "z", "#888888") + "\n";

  // Sole heights with contact shading.
  o += "<rect x=\"" + std::to_string(kLeft) + "\" y=\"" + std::to_string(y_feet) + "\" width=\"" +
       F(plot_w) + "\" height=\"" + std::to_string(kPanel) +
       "\" fill=\"#fafafa\" stroke=\"#dddddd\"/>\n";
  const char* const foot_colours[] = {"#4c9a2a", "#2a7a9a"};
  for (int f = 0; f < 2 && static_cast<int>(s.contacts.size()) == 2 * T; ++f) {
    // Contact runs as rectangles in the lower (left foot) or upper (right foot) half.
    int begin = -1;
    for (int t = 0; t <= T; ++t) {
      const bool on = t < T && s.contacts[2 * t + f];
      if (on && begin < 0) begin = t;
      if (!on && begin >= 0) {
        o += "<rect class=\"contact\" x=\"" + F(frame_x(begin)) + "\" y=\"" +
             std::to_string(y_feet + kPanel - 6 - 6 * f) + "\" width=\"" +
             F(std::max(1.0, frame_x(t) - frame_x(begin))) + "\" height=\"5\" fill=\"" +
             foot_colours[f] + "\" opacity=\"0.35\"/>";
        begin = -1;
      }
    }
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::vector<const view::ViewSeries*> feet;
  for (const view::ViewSeries& v : s.series) {
    if (v.group != "feet") continue;
    feet.push_back(&v);
    for (const float x : v.values) {
      if (std::isfinite(x)) lo = std::min<double>(lo, x), hi = std::max<double>(hi, x);
    }
  }
  if (!(hi > lo)) lo = 0, hi = 0.1;
  for (size_t f = 0; f < feet.size(); ++f) {
    std::vector<double> v(feet[f]->values.begin(), feet[f]->values.end());
    o += Line(v, y_feet, lo, hi, foot_colours[f % 2], "foot-height");
  }
  o += "\n" + Label(4, y_feet + 12, "sole z") +
       Label(4, y_feet + 24, FormatNumber(hi, 3) + " m", "#888888") +
       Label(4, y_feet + kPanel, FormatNumber(lo, 3) + " m", "#888888") + "\n";

  // The source strip: kept pieces, this sample, cut-away ranges with reasons.
  const int S = std::max(1, s.source_frames);
  auto source_x = [&](double t) { return kLeft + plot_w * t / S; };
  o += Label(4, y_strip + 13, "source") + "<rect x=\"" + std::to_string(kLeft) + "\" y=\"" +
       std::to_string(y_strip) + "\" width=\"" + F(plot_w) + "\" height=\"" +
       std::to_string(kStrip) + "\" fill=\"#eeeeee\"/>";
  for (const auto& [b, e] : s.pieces) {
    o += "<rect class=\"piece\" x=\"" + F(source_x(b)) + "\" y=\"" + std::to_string(y_strip) +
         "\" width=\"" + F(source_x(e) - source_x(b)) + "\" height=\"" + std::to_string(kStrip) +
         "\" fill=\"#b7dca7\"/>";
  }
  o += "<rect class=\"this-sample\" x=\"" + F(source_x(s.frame_offset)) + "\" y=\"" +
       std::to_string(y_strip) + "\" width=\"" +
       F(source_x(s.frame_offset + T) - source_x(s.frame_offset)) + "\" height=\"" +
       std::to_string(kStrip) + "\" fill=\"#4c9a2a\"/>";
  for (const view::ViewCut& c : s.cuts) {
    const std::string why = c.stage + "/" + c.reason;
    o += "<rect class=\"cut\" data-reason=\"" + EscapeXml(why) + "\" x=\"" + F(source_x(c.begin)) +
         "\" y=\"" + std::to_string(y_strip) + "\" width=\"" +
         F(std::max(2.0, source_x(c.end) - source_x(c.begin))) + "\" height=\"" +
         std::to_string(kStrip) + "\" fill=\"#d62728\"><title>" +
         EscapeXml(why + " (source frames " + std::to_string(c.begin) + "–" +
                   std::to_string(c.end) + "): " + c.details) +
         "</title></rect>";
    // Labels of cuts in the right half end at the cut, so they stay inside the picture.
    const bool right = c.begin > S / 2;
    o += Label(static_cast<int>(right ? source_x(c.end) : source_x(c.begin)), y_strip + kStrip + 11,
               why, "#a01010", right ? "end" : "start");
  }
  if (s.cuts.empty()) {
    o += Label(kWidth - kRight, y_strip + kStrip + 11, "no cuts", "#888888", "end");
  }
  o += "\n</svg>\n";
  return o;
}

}  // namespace ikeer::curation
