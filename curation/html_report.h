// The run report: one self-contained HTML page (inline CSS and SVG, no scripts, no network)
// that a person triaging a curated dataset opens first. Built from a run folder's merged
// listings (see run_layout.h and run_outputs.h):
//
//   run.json, stats.json, manifest.jsonl, rejected.jsonl  (required)
//   reports/<id>.json                                      (linked to when present)
//   view.html                                              (`ikeer view`; sequences link to it)
//   shards/*.tar                                           (per-sample time plots, few samples)
//   workspace/workspace.svg, workspace/workspace.json      (`ikeer workspace`; shown when present)
//
// Sections: header with totals and an "incomplete run" banner; the stage funnel (SVG bars and
// a table with counts and time per stage); drop/fail reasons with example sequences; one
// histogram per numeric metric of the kept sequences (with few samples: a time plot per sample
// and a table of their metrics instead); the worst kept sequences per metric;
// the robot's workspace (the picture inline, the fraction of human wrist targets outside the
// reachability maps per wrist) when the folder has one; then any extra sections the caller
// passes in (e.g. `ikeer eval` adds its own).
//
// Conventions the page states in its header:
//  - a metric value of null (NaN when written) means "not defined for this sequence" (e.g.
//    skating when the feet never touch the ground). It is counted as "n/a", never as 0, and
//    never ranked;
//  - "worst" is the highest value, except for metrics whose name contains "ncc", "align" or
//    "diversity" (higher is better), where it is the lowest. Ties go to the smaller id.
//
// Its parts: report_inputs.h reads and checks the folder, report_statistics.h computes the
// numbers, report_sections.h renders each section (one file per section, sharing
// report_page.h), report_sequence_plots.h draws the per-sample plots; this file puts the page
// together and writes it.
//
// The page is a pure function of the input files and the options: the same run gives the same
// bytes (no clock, no absolute paths; links are relative to the page's folder).
//
// Typical use:
//   curation::ReportOptions opts;
//   opts.extra_sections.push_back({"eval", "Evaluation", "<p>" + EscapeXml(text) + "</p>"});
//   std::filesystem::path page = curation::WriteHtmlReport(out_dir, opts);
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "curation/report_inputs.h"
#include "curation/report_statistics.h"

namespace ikeer::retarget {
struct RobotDescription;
}  // namespace ikeer::retarget

namespace ikeer::curation {

// A section the caller adds to the page, after the built-in ones and in the order given.
struct ReportSection {
  std::string id;     // HTML anchor: [A-Za-z0-9_-]+, unique on the page
  std::string title;  // plain text (escaped by the report)
  std::string html;   // body markup, inserted verbatim: escape any text in it with EscapeXml
                      // (svg_chart.h) and keep it well-formed (close every element)
};

struct ReportOptions {
  std::filesystem::path output;  // the page to write; empty = OUT/report.html
  int max_examples = 10;         // example sequences listed per drop/fail reason
  int worst_count = 5;           // worst kept sequences listed per metric
  int histogram_bins = 0;        // bins per histogram; 0 = AutoBinCount(values)
  // The `ikeer view` page every kept sequence links to (view.html#sample=KEY); empty =
  // OUT/view.html when it exists, else no links.
  std::filesystem::path view_page;
  // With at most this many kept samples the page shows a time plot per sample (E_m vs E_a,
  // sole heights and contacts, cut ranges; report_sequence_plots.h) and a table of their
  // metrics instead of histograms. 0 = never. The plots need the shards and the run's robot.
  int sequence_plots_max = 12;
  // The robot for the plots' FK; null = the robot.yaml recorded in run.json's config.
  std::shared_ptr<const retarget::RobotDescription> robot;
  std::vector<ReportSection> extra_sections;
};

// Renders the page. `page_dir` is the folder the page will be written to (links to
// reports/<id>.json are made relative to it). Throws ikeer::Error when stats.json lacks a
// field the page needs, or an extra section's id is invalid or duplicate.
std::string RenderHtmlReport(const ReportInputs& inputs, const ReportOptions& options,
                             const std::filesystem::path& page_dir);

// Load + render + atomic write; returns the path of the page written.
std::filesystem::path WriteHtmlReport(const std::filesystem::path& out_dir,
                                      const ReportOptions& options = {});

}  // namespace ikeer::curation
