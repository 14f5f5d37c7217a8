#include "curation/report_sections.h"

#include <string>

#include "curation/svg_chart.h"

namespace ikeer::curation {
using nlohmann::json;

// The robot's reach vs the human's (`ikeer workspace`): the numbers of workspace.json, then
// its picture inline.
std::string WorkspaceSection(const ReportPage& page) {
  if (!page.HasWorkspace()) return "";
  const std::string where = (page.in().out_dir / "workspace" / "workspace.json").string();
  std::string h = "<section id=\"workspace\"><h2>Workspace</h2>\n";
  const json& w = page.in().workspace;
  if (w.is_object()) {
    const json& opt = Member(w, "options");
    const json& seqs = Member(w, "sequences");
    const int64_t n_seq = seqs.is_array() ? static_cast<int64_t>(seqs.size()) : 0;
    h += "<p>Reachability maps (OctoMap, <code>workspace/&lt;point&gt;.bt</code>) of the "
         "robot's wrists in its pelvis frame, from " +
         std::to_string(AsCount(Member(opt, "samples"), where + ": options.samples")) +
         " joint-space samples each at " +
         EscapeXml(FormatNumber(AsNumber(Member(opt, "resolution_m"), where))) +
         " m leaves, against the scaled human wrist targets of the first " + std::to_string(n_seq) +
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
             Td("<code>" + EscapeXml(AsString(Member(e, "point"))) + "</code>") +
             CountCell(frames) + CountCell(outside) +
             Td(Percent(static_cast<double>(outside), frames), "num") + "</tr>\n";
      }
    }
    const int64_t frames = AsCount(Member(w, "frames"), where + ": frames");
    const int64_t any = AsCount(Member(w, "frames_any_outside"), where + ": frames_any_outside");
    h += "<tr data-keypoint=\"any\"><td>any wrist</td><td></td>" + CountCell(frames) +
         CountCell(any) + Td(Percent(static_cast<double>(any), frames), "num") +
         "</tr>\n</table>\n";
  }
  if (!page.in().workspace_svg.empty()) {
    h += "<figure class=\"workspace\">" + page.in().workspace_svg +
         "<figcaption>Green: the robot's reachable wrist positions projected on the side and "
         "front planes (darker: more reachable leaves along the line of sight). Dots: the "
         "scaled human wrist targets, red when outside the map.</figcaption></figure>\n";
  }
  return h + "</section>\n";
}

}  // namespace ikeer::curation
