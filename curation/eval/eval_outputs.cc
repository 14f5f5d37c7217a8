#include "curation/eval/eval_outputs.h"

#include <cmath>

#include "curation/svg_chart.h"

namespace ikeer::curation {
namespace {

using nlohmann::json;

// One column of the table: its key in eval.json, its heading (with unit and the better
// direction) and what it is.
struct Column {
  const char* key;
  const char* heading;
  const char* definition;
};

const std::vector<Column>& Columns() {
  static const std::vector<Column> columns = {
      {"g_mpjpe", "G_MPJPE (m) ↓",
       "mean ‖p_robot − p_target‖ over frames and PHUMA's 12 keypoints (hips, knees, ankles, "
       "shoulders, elbows, wrists) against the scaled human targets, global frame"},
      {"foot_contact_distance", "foot contact distance (m) ↓",
       "mean |z| of the robot's toe and heel points on the frames where the human foot is in "
       "contact"},
      {"skating_velocity", "skating velocity (m/s) ↓",
       "mean horizontal speed of the robot's toe and heel points while within 2.5 mm of the "
       "ground; NaN when the feet never touch it (never 0)"},
      {"align", "Align ↑",
       "BEAT2 beat consistency (BC, not ×10) of the robot links standing for the upper-body "
       "joints (the keypoint map's metrics.align: torso or head, shoulders, elbows, wrists), "
       "pelvis-relative, each link's speed "
       "normalised by its mean speed over this variant's scored samples (metrics.md); corpus "
       "value Σ BC·(T − 120) / Σ (T − 120)"},
      {"ncc", "NCC ↑",
       "NCC(E_m, E_a): motion energy of the upper-body keypoints (metrics.energy, what the "
       "energy-envelope loss optimises) against the audio energy envelope (method.md)"},
      {"jerk", "jerk (m/s³) ↓",
       "mean ‖Δ³p‖·fps³ of the hands and feet (the keypoint map's metrics.jerk points) at the "
       "motion's frame rate"},
      {"joint_violation", "joint violation (rad) ↓",
       "mean amount beyond the URDF joint limits over all frames and joints (an overshoot "
       "within 1e-9 rad is float rounding and counts as 0)"},
      {"diversity", "diversity (m) ↑",
       "L1 diversity Σ S / Σ T (metrics.md) of the same pelvis-relative upper-body link "
       "positions"},
      {"fps", "frames/s",
       "speed of the variant's run: frames processed ÷ wall time of the run in this evaluation "
       "(all worker threads); when the run was already complete nothing was timed and the "
       "figure is frames ÷ stage time summed over workers from its stats.json (one worker's "
       "rate, without I/O), marked *"},
  };
  return columns;
}

// The feasibility table (OmniRetarget / holosoma; filters/feasibility_metrics.h).
const std::vector<Column>& FeasibilityColumns() {
  static const std::vector<Column> columns = {
      {"penetration_ground_duration", "ground penetration duration ↓",
       "fraction of frames on which the lowest point of the robot's collision capsules is more "
       "than 1 cm below the floor (holosoma's penetration tolerance)"},
      {"penetration_ground_depth", "ground penetration depth (m) ↓",
       "mean depth below the floor over those frames (NaN when there are none)"},
      {"penetration_ground_max", "max ground penetration (m) ↓",
       "the deepest any frame goes below the floor"},
      {"penetration_self_duration", "self-penetration duration ↓",
       "fraction of frames on which two capsules of the robot's collision file (a checked "
       "pair) interpenetrate by more than 1 cm"},
      {"penetration_self_depth", "self-penetration depth (m) ↓",
       "mean depth of the deepest pair over those frames (NaN when there are none)"},
      {"penetration_self_max", "max self-penetration (m) ↓", "the deepest any frame goes"},
      {"sliding_duration", "foot-sliding duration ↓",
       "fraction of the contact frames (some foot labelled in contact) on which a contact "
       "foot's toe moved more than 1 cm horizontally since the previous frame (holosoma)"},
      {"contact_preservation", "contact preservation ↑",
       "fraction of the contact frames on which every contact foot's lowest sole point is "
       "within 2 cm of the floor (holosoma's contact threshold)"},
      {"zmp_margin_max", "max ZMP margin (m) ↓",
       "the largest distance of the zero-moment point (whole-body dynamics) outside the "
       "support polygon of the contact feet over every scored frame; <= 0: always inside"},
      {"zmp_double_support_outside", "ZMP outside, double support ↓",
       "fraction of the frames with both feet labelled in contact on which the zero-moment "
       "point lies outside the two soles' polygon (the frames the zmp loss works on)"},
  };
  return columns;
}

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json UnitsJson() {
  json units = json::object();
  for (const auto& [key, unit] : EvalUnits()) units[key] = unit;
  return units;
}

std::string Cell(double v) { return FormatNumber(v, 4); }

std::string FpsCell(const EvalRow& row) {
  if (!std::isfinite(row.fps) || row.fps <= 0) return "NaN";
  return FormatNumber(std::round(row.fps), 6) + (row.fps_source == "run" ? "" : " *");
}

std::string SequencesSentence(const EvalTable& t) {
  std::string s = std::to_string(t.ids.size()) + " sequences kept by every variant (" +
                  std::to_string(t.samples) + " samples, " + std::to_string(t.frames) +
                  " frames at " + FormatNumber(t.fps, 4) + " fps) are scored";
  s += "; " + std::to_string(t.not_kept_by_all) + " kept by some variants only and " +
       std::to_string(t.different_pieces) + " cut into different samples are left out.";
  return s;
}

std::string HumanSentence(const EvalTable& t) {
  return "Align of the human source, the reference retargeting should approach: " +
         Cell(t.human.align_links) +
         " like-for-like (the joints the first robot's links stand for, each normalised by its "
         "mean "
         "speed over these samples, as the robot rows are; diversity over the same joints, "
         "NCC over the joints the energy keypoints track, pelvis-relative as the robot's), " +
         Cell(t.human.align) +
         " by the code of record (the 13 upper-body joints with BEAT2's mean joint speeds, "
         "metrics.md; comparable with the papers' human figures).";
}

std::string ConventionsSentence(const EvalTable& t) {
  return std::string("Align mode: ") + retarget::BeatModeName(t.align_mode) +
         ". Means are frame-weighted over the scored sequences; a sequence whose value is "
         "undefined (NaN) is left out of that mean, and a column with no defined value is NaN. "
         "Per-sequence values come from each variant's retarget_metrics stage; Align and "
         "diversity are recomputed from the shard samples (float32) by the robot's FK.";
}

std::string FeasibilitySentence() {
  return "Conventions of holosoma_retargeting's evaluation (evaluation/eval_retargeting.py), with "
         "the robot's collision capsules as its geometry and the retargeting's contact labels as "
         "the human contacts; durations, sliding and preservation are frame-weighted over the "
         "scored sequences, depths are pooled over the penetrating frames, maxima are over all "
         "scored frames. Per-sequence values come from each variant's retarget_metrics stage.";
}

}  // namespace

json EvalJson(const EvalTable& t, const EvalDescription& d) {
  json out;
  out["name"] = d.name;
  out["command"] = d.command;
  out["corpus"] = d.corpus;
  out["align_mode"] = retarget::BeatModeName(t.align_mode);
  out["sequences"] = t.ids.size();
  out["samples"] = t.samples;
  out["frames"] = t.frames;
  out["motion_fps"] = t.fps;
  out["excluded"] = {{"not_kept_by_all", t.not_kept_by_all},
                     {"different_pieces", t.different_pieces}};
  out["ids"] = t.ids;
  out["human"] = {
      {"align", NumberOrNull(t.human.align)}, {"align_links", NumberOrNull(t.human.align_links)},
      {"ncc", NumberOrNull(t.human.ncc)},     {"diversity", NumberOrNull(t.human.diversity)},
      {"align_scored", t.human.align_scored}, {"align_skipped", t.human.align_skipped}};
  out["units"] = UnitsJson();
  json definitions = json::object();
  for (const Column& c : Columns()) definitions[c.key] = c.definition;
  for (const Column& c : FeasibilityColumns()) definitions[c.key] = c.definition;
  out["definitions"] = definitions;
  json variants = json::array();
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const EvalRow& row = t.rows[i];
    json v;
    v["label"] = row.label;
    v["job"] = i < d.job_files.size() ? d.job_files[i] : "";
    for (const std::string& key : EvalMetricKeys()) v[key] = NumberOrNull(row.Get(key));
    for (const std::string& key : FeasibilityKeys()) v[key] = NumberOrNull(row.Get(key));
    v["fps_source"] = row.fps_source;
    v["units"] = UnitsJson();
    v["sequences"] = t.ids.size();
    v["frames"] = t.frames;
    v["align_scored"] = row.align_scored;
    v["align_skipped"] = row.align_skipped;
    v["run"] = {{"kept", row.kept}, {"dropped", row.dropped}, {"failed", row.failed}};
    variants.push_back(v);
  }
  out["variants"] = variants;
  return out;
}

std::string EvalMarkdown(const EvalTable& t, const EvalDescription& d) {
  std::string md = "# Retargeting evaluation: " + d.name + "\n\n";
  md += "Made by `" + d.command + "` on the corpus `" + d.corpus + "`. " + SequencesSentence(t) +
        "\n\n";
  md += "| variant |";
  std::string rule = "|---|";
  for (const Column& c : Columns()) {
    md += std::string(" ") + c.heading + " |";
    rule += "---:|";
  }
  md += "\n" + rule + "\n";
  for (const EvalRow& row : t.rows) {
    md += "| " + row.label + " |";
    for (const std::string& key : EvalMetricKeys()) {
      md += " " + (key == "fps" ? FpsCell(row) : Cell(row.Get(key))) + " |";
    }
    md += "\n";
  }
  md += "| human source, like-for-like | – | – | – | " + Cell(t.human.align_links) + " | " +
        Cell(t.human.ncc) + " | – | – | " + Cell(t.human.diversity) + " | – |\n";
  md += "| human source, code of record | – | – | – | " + Cell(t.human.align) +
        " | – | – | – | – | – |\n\n";
  md += HumanSentence(t) + "\n\n" + ConventionsSentence(t) + "\n\n";
  for (const Column& c : Columns()) {
    md += std::string("- **") + c.heading + "**: " + c.definition + ".\n";
  }
  md += "\n## Physical feasibility (OmniRetarget / holosoma)\n\n| variant |";
  rule = "|---|";
  for (const Column& c : FeasibilityColumns()) {
    md += std::string(" ") + c.heading + " |";
    rule += "---:|";
  }
  md += "\n" + rule + "\n";
  for (const EvalRow& row : t.rows) {
    md += "| " + row.label + " |";
    for (const Column& c : FeasibilityColumns()) md += " " + Cell(row.Get(c.key)) + " |";
    md += "\n";
  }
  md += "\n" + FeasibilitySentence() + "\n\n";
  for (const Column& c : FeasibilityColumns()) {
    md += std::string("- **") + c.heading + "**: " + c.definition + ".\n";
  }
  return md;
}

std::string EvalHtmlSection(const EvalTable& t, const EvalDescription& d) {
  std::string h = "<p>Made by <code>" + EscapeXml(d.command) + "</code> on the corpus <code>" +
                  EscapeXml(d.corpus) + "</code>. " + EscapeXml(SequencesSentence(t)) + "</p>\n";
  h += "<table id=\"eval-table\"><tr><th>variant</th>";
  for (const Column& c : Columns()) {
    h += "<th title=\"" + EscapeXml(c.definition) + "\">" + EscapeXml(c.heading) + "</th>";
  }
  h += "</tr>\n";
  for (const EvalRow& row : t.rows) {
    h += "<tr data-variant=\"" + EscapeXml(row.label) + "\"><td><a href=\"variants/" +
         EscapeXml(row.label) + "/report.html\">" + EscapeXml(row.label) + "</a></td>";
    for (const std::string& key : EvalMetricKeys()) {
      h += "<td class=\"num\">" + EscapeXml(key == "fps" ? FpsCell(row) : Cell(row.Get(key))) +
           "</td>";
    }
    h += "</tr>\n";
  }
  h += "<tr data-variant=\"human\"><td>human source, like-for-like</td><td>–</td><td>–</td>"
       "<td>–</td><td class=\"num\">" +
       EscapeXml(Cell(t.human.align_links)) + "</td><td class=\"num\">" +
       EscapeXml(Cell(t.human.ncc)) + "</td><td>–</td><td>–</td><td class=\"num\">" +
       EscapeXml(Cell(t.human.diversity)) + "</td><td>–</td></tr>\n";
  h += "<tr data-variant=\"human-code-of-record\"><td>human source, code of record</td>"
       "<td>–</td><td>–</td><td>–</td><td class=\"num\">" +
       EscapeXml(Cell(t.human.align)) +
       "</td><td>–</td><td>–</td><td>–</td><td>–</td><td>–</td></tr>\n</table>\n";
  h += "<h3>Physical feasibility (OmniRetarget / holosoma)</h3>\n<table id=\"feasibility-table\">"
       "<tr><th>variant</th>";
  for (const Column& c : FeasibilityColumns()) {
    h += "<th title=\"" + EscapeXml(c.definition) + "\">" + EscapeXml(c.heading) + "</th>";
  }
  h += "</tr>\n";
  for (const EvalRow& row : t.rows) {
    h += "<tr data-variant=\"" + EscapeXml(row.label) + "\"><td>" + EscapeXml(row.label) + "</td>";
    for (const Column& c : FeasibilityColumns()) {
      h += "<td class=\"num\">" + EscapeXml(Cell(row.Get(c.key))) + "</td>";
    }
    h += "</tr>\n";
  }
  h += "</table>\n<p>" + EscapeXml(FeasibilitySentence()) + "</p>\n";
  h += "<p>" + EscapeXml(HumanSentence(t)) + "</p>\n<p>" + EscapeXml(ConventionsSentence(t)) +
       " The sections above describe the run of the first variant (" +
       EscapeXml(t.rows.empty() ? "" : t.rows.front().label) +
       "); each variant's own report is linked from its row.</p>\n<ul>";
  for (const Column& c : Columns()) {
    h += "<li><b>" + EscapeXml(c.heading) + "</b>: " + EscapeXml(c.definition) + ".</li>";
  }
  for (const Column& c : FeasibilityColumns()) {
    h += "<li><b>" + EscapeXml(c.heading) + "</b>: " + EscapeXml(c.definition) + ".</li>";
  }
  h += "</ul>";
  return h;
}

}  // namespace ikeer::curation
