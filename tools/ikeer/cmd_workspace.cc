// `ikeer workspace JOB [--out DIR] [--sequences N]`: the robot's reachable workspace next to the
// human's (the IK-EER paper's Fig. 2 idea). Builds or loads the job's reachability maps
// (filters/reachability_map.h) from the cache the runner uses (OUT/cache), then writes
//
//   OUT/workspace/<point>.bt       one OctoMap per wrist (the robot point it tracks)
//   OUT/workspace/workspace.svg    per wrist a side (x-z) and a front (y-z) projection of the
//                                  reachable leaves in the robot's root frame, with the scaled
//                                  human wrist targets of the first N sequences drawn over them
//                                  (outside the map in red)
//   OUT/workspace/workspace.json   the numbers: frames and the fraction outside, per wrist
//
// The run report (curation/html_report.h) shows the picture and the numbers when they exist.
//
// Which maps: the wrists, options and keypoint map of the job's `robot_attributes` stage (its
// defaults when the job has none), so the command and the stage share one cache entry. The
// targets are the job's own: its `load`, `human_fk` and `retarget_targets` stages run in-process
// (the product the retargeting stages track), expressed in the root frame of the *target* root
// pose (p*(root), R_WR from the human): no IK is run.
// workspace.json holds no clock or absolute path, so the same job gives the same bytes; the
// build time goes to stdout.
//
// One command per file (tools/ikeer/); ~530 lines: what to map, the human side, the picture
// and the command, in that order.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/core/job_resources.h"
#include "curation/core/sequence.h"
#include "curation/job_config.h"
#include "curation/open_job.h"
#include "curation/run_info.h"
#include "curation/run_layout.h"
#include "curation/runner.h"
#include "curation/svg_chart.h"
#include "filters/reachability_map.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "io/hash.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "tools/ikeer/command.h"

namespace {

using namespace ikeer;
namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string job;
  std::string out;
  int sequences = 8;
  std::vector<std::string> overrides;
};

// ---- what to map -------------------------------------------------------------------------

// The job's parameters of stage `name` (the first such stage), else the stage's defaults; null
// when no such stage is registered.
std::unique_ptr<curation::Params> StageParams(const curation::JobConfig& job,
                                              const curation::StageRegistry& registry,
                                              const std::string& name) {
  for (const curation::StageConfig& s : job.stages) {
    if (s.stage == name) return std::make_unique<curation::Params>(s.params);
  }
  const curation::StageInfo* info = registry.Find(name);
  if (info == nullptr) return nullptr;
  return std::make_unique<curation::Params>(curation::DefaultParams(info->params));
}

struct ReachSetup {
  filters::ReachabilityOptions options;
  // Of the keypoint map; human_wrists: the keypoints tracking the human wrists.
  std::vector<std::string> keypoints = {"human_wrists"};
};

// robot_attributes' reach_* parameters when that stage declares them (it is the stage whose
// cache entry we want to share), else the library defaults.
ReachSetup ReadReachSetup(const curation::JobConfig& job, const curation::StageRegistry& registry) {
  ReachSetup s;
  const std::unique_ptr<curation::Params> attrs = StageParams(job, registry, "robot_attributes");
  if (attrs) {
    const curation::Params& p = *attrs;
    if (p.Has("reach_keypoints")) s.keypoints = p.GetStringList("reach_keypoints");
    if (p.Has("reach_samples")) s.options.samples = p.GetInt("reach_samples");
    if (p.Has("reach_resolution_m")) s.options.resolution_m = p.GetDouble("reach_resolution_m");
    if (p.Has("reach_tolerance_m")) s.options.tolerance_m = p.GetDouble("reach_tolerance_m");
    if (p.Has("reach_seed")) s.options.seed = static_cast<uint64_t>(p.GetInt("reach_seed"));
  }
  return s;
}

// ---- the human side ----------------------------------------------------------------------

struct HumanTargets {
  std::vector<std::string> ids;                   // sequences used
  json skipped = json::array();                   // [{id, reason}] of those that could not be
  std::vector<std::vector<Eigen::Vector3d>> p_R;  // per reach keypoint: p_RE of every frame
  int64_t frames = 0;                             // frames with finite targets
  int64_t non_finite = 0;                         // frames left out (a NaN in the motion)
};

// The job's own targets (load -> human_fk -> retarget_targets, with its parameters), so the
// picture shows what the retargeting stages track.
HumanTargets ComputeHumanTargets(const curation::OpenedJob& job, const retarget::KeypointMap& map,
                                 const std::vector<int>& keypoints, int max_sequences) {
  std::vector<std::unique_ptr<curation::Stage>> stages;
  for (const char* name : {"load", "human_fk", "retarget_targets"}) {
    const std::unique_ptr<curation::Params> p = StageParams(job.config, job.stages, name);
    Check(p != nullptr, std::string("stage ") + name + " is not registered");
    stages.push_back(job.stages.Find(name)->create(*p, job.resources));
  }
  HumanTargets h;
  h.p_R.resize(keypoints.size());
  for (const io::SequenceRef& ref : job.SelectSequences()) {
    if (static_cast<int>(h.ids.size()) >= max_sequences) break;
    curation::Sequence seq;
    seq.ref = ref;
    std::string problem;
    // A broken sequence is skipped and listed, never the end of the command (stages throw
    // for inputs they cannot work with, as the runner expects).
    for (const std::unique_ptr<curation::Stage>& stage : stages) {
      try {
        const curation::StageResult r = stage->Process(seq);
        if (r.decision != curation::Decision::kKeep) problem = r.reason + ": " + r.details;
      } catch (const std::exception& e) {
        problem = e.what();
      }
      if (!problem.empty()) break;
    }
    if (!problem.empty()) {
      h.skipped.push_back({{"id", ref.id}, {"reason", problem}});
      continue;
    }
    h.ids.push_back(ref.id);
    const retarget::RetargetTargets& targets = seq.retarget->targets;
    for (int t = 0; t < targets.frames(); ++t) {
      const Eigen::Matrix3d& R_WR = targets.root_rotation(t);
      const Eigen::Vector3d& p_WR = targets.position(t, map.root());
      std::vector<Eigen::Vector3d> p(keypoints.size());
      bool finite = R_WR.allFinite() && p_WR.allFinite();
      for (size_t e = 0; e < keypoints.size() && finite; ++e) {
        p[e] = R_WR.transpose() * (targets.position(t, keypoints[e]) - p_WR);
        finite = p[e].allFinite();
      }
      if (!finite) {
        ++h.non_finite;
        continue;
      }
      ++h.frames;
      for (size_t e = 0; e < keypoints.size(); ++e) h.p_R[e].push_back(p[e]);
    }
  }
  return h;
}

// ---- the picture -------------------------------------------------------------------------

// A view: which root-frame axes are drawn across (h) and up (v); d is the depth axis.
struct View {
  const char* id;
  const char* title;
  int h, v, d;
};
constexpr View kViews[] = {{"sagittal", "side view (x–z): forward →", 0, 2, 1},
                           {"frontal", "front view (y–z): robot's left →", 1, 2, 0}};

// Reachable leaves projected along a view's depth axis: (h cell, v cell) -> max-depth leaves.
std::map<std::pair<int, int>, int64_t> Project(const octomap::OcTree& tree, const View& view) {
  const double res = tree.getResolution();
  std::map<std::pair<int, int>, int64_t> cells;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int n = std::max(1, static_cast<int>(std::lround(it.getSize() / res)));
    const double c[3] = {it.getX(), it.getY(), it.getZ()};
    const double lo_h = c[view.h] - it.getSize() / 2;
    const double lo_v = c[view.v] - it.getSize() / 2;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const int hc = static_cast<int>(std::floor((lo_h + (i + 0.5) * res) / res));
        const int vc = static_cast<int>(std::floor((lo_v + (j + 0.5) * res) / res));
        cells[{hc, vc}] += n;
      }
    }
  }
  return cells;
}

struct Extent {
  double lo = 1e9, hi = -1e9;
  void Add(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  double mid() const { return 0.5 * (lo + hi); }
  double span() const { return hi - lo; }
};

constexpr int kPanel = 380;   // plot square (px)
constexpr int kMarginL = 46;  // room for the v tick labels
constexpr int kGap = 30;
constexpr int kRowTitle = 46;
constexpr int kLegend = 58;
constexpr int kMaxDrawnPerPanel = 1500;  // points drawn per panel (all are counted)
const char* const kReachFills[] = {"#dbeed3", "#b7dca7", "#8fc67c", "#63a852"};

std::string F(double x) { return curation::FormatFixed(x, 1); }

std::string RenderSvg(const filters::ReachabilityMaps& maps,
                      const std::vector<std::string>& keypoint_names, const HumanTargets& human,
                      const std::vector<std::vector<bool>>& inside,
                      const std::vector<double>& fraction_outside) {
  const int num = maps.num_effectors();
  // One scale (px per metre) for every panel, so sizes compare across views and wrists.
  Extent ext[3];
  std::vector<std::vector<std::map<std::pair<int, int>, int64_t>>> proj(num);
  const double res = maps.options().resolution_m;
  for (int e = 0; e < num; ++e) {
    for (const View& view : kViews) {
      proj[e].push_back(Project(maps.tree(e), view));
      for (const auto& [cell, n] : proj[e].back()) {
        ext[view.h].Add(cell.first * res);
        ext[view.h].Add((cell.first + 1) * res);
        ext[view.v].Add(cell.second * res);
        ext[view.v].Add((cell.second + 1) * res);
      }
    }
    for (const Eigen::Vector3d& p : human.p_R[e]) {
      for (int a = 0; a < 3; ++a) ext[a].Add(std::clamp(p(a), -1.5, 1.5));
    }
  }
  for (Extent& x : ext) {
    if (x.lo > x.hi) x.lo = -0.5, x.hi = 0.5;  // nothing at all: a unit box around the pelvis
  }
  const double span = std::max({ext[0].span(), ext[1].span(), ext[2].span()}) + 0.1;
  const double s = kPanel / span;  // px per metre

  const int panel_w = kMarginL + kPanel + kGap;
  const int width = 2 * panel_w + 10;
  const int row_h = kRowTitle + kPanel + 34;
  const int height = kLegend + num * row_h;
  std::string o;
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"ikeer-workspace\" width=\"" +
       std::to_string(width) + "\" height=\"" + std::to_string(height) + "\" viewBox=\"0 0 " +
       std::to_string(width) + " " + std::to_string(height) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(width) + "\" height=\"" +
       std::to_string(height) + "\" fill=\"#ffffff\"/>\n";
  // Legend.
  o += "<g class=\"ws-legend\">";
  int lx = 10;
  for (int i = 0; i < 4; ++i) {
    o += "<rect x=\"" + std::to_string(lx + 12 * i) +
         "\" y=\"10\" width=\"12\" height=\"12\" "
         "fill=\"" +
         kReachFills[i] + "\"/>";
  }
  lx += 56;
  o += "<text x=\"" + std::to_string(lx) + "\" y=\"21\">robot reach (darker: more reachable " +
       "leaves along the line of sight)</text>";
  lx += 400;
  o += "<circle cx=\"" + std::to_string(lx) + "\" cy=\"16\" r=\"4\" fill=\"#1f5fa8\"/><text x=\"" +
       std::to_string(lx + 8) + "\" y=\"21\">human wrist target in reach</text>";
  lx += 200;
  o += "<circle cx=\"" + std::to_string(lx) + "\" cy=\"16\" r=\"4\" fill=\"#d62728\"/><text x=\"" +
       std::to_string(lx + 8) + "\" y=\"21\">outside</text>";
  o += "<text x=\"10\" y=\"44\" fill=\"#555555\">" +
       curation::EscapeXml(
           "Root (pelvis) frame, metres; + is the pelvis. Targets: scaled human wrists, " +
           std::to_string(human.ids.size()) + " sequence(s), " + std::to_string(human.frames) +
           " frames; in reach: within " + curation::FormatNumber(maps.options().tolerance_m) +
           " m of a reachable " + curation::FormatNumber(res) + " m leaf.") +
       "</text></g>\n";

  for (int e = 0; e < num; ++e) {
    const int top = kLegend + e * row_h;
    o += "<g class=\"ws-effector\" data-keypoint=\"" + curation::EscapeXml(keypoint_names[e]) +
         "\" data-point=\"" + curation::EscapeXml(maps.effector(e)) + "\">\n";
    o += "<text x=\"10\" y=\"" + std::to_string(top + 22) +
         "\" font-size=\"15\" "
         "font-weight=\"bold\">" +
         curation::EscapeXml(keypoint_names[e] + " → " + maps.effector(e) + ": " +
                             curation::FormatFixed(100.0 * fraction_outside[e], 1) + " % of " +
                             std::to_string(human.frames) + " frames outside the robot's reach") +
         "</text>\n";
    for (int vi = 0; vi < 2; ++vi) {
      const View& view = kViews[vi];
      const int x0 = vi * panel_w + kMarginL;
      const int y0 = top + kRowTitle;
      const double h_lo = ext[view.h].mid() - 0.5 * kPanel / s;
      const double v_hi = ext[view.v].mid() + 0.5 * kPanel / s;
      auto px = [&](double h) { return x0 + (h - h_lo) * s; };
      auto py = [&](double v) { return y0 + (v_hi - v) * s; };
      o += "<g class=\"ws-panel\" data-view=\"" + std::string(view.id) + "\">\n";
      o += "<text x=\"" + std::to_string(x0) + "\" y=\"" + std::to_string(y0 - 5) +
           "\" fill=\"#333333\">" + curation::EscapeXml(view.title) + "</text>\n";
      o += "<rect x=\"" + std::to_string(x0) + "\" y=\"" + std::to_string(y0) + "\" width=\"" +
           std::to_string(kPanel) + "\" height=\"" + std::to_string(kPanel) +
           "\" fill=\"#fafafa\" stroke=\"#999999\"/>\n";
      // Grid and tick labels every 0.25 m.
      o += "<g class=\"ws-grid\" stroke=\"#e4e4e4\" stroke-width=\"1\">";
      std::string labels;
      const double step = 0.25;
      for (double g = std::ceil(h_lo / step) * step; g <= h_lo + kPanel / s; g += step) {
        o += "<line x1=\"" + F(px(g)) + "\" y1=\"" + std::to_string(y0) + "\" x2=\"" + F(px(g)) +
             "\" y2=\"" + std::to_string(y0 + kPanel) + "\"/>";
        labels += "<text x=\"" + F(px(g)) + "\" y=\"" + std::to_string(y0 + kPanel + 14) +
                  "\" text-anchor=\"middle\">" +
                  curation::FormatNumber(std::abs(g) < 1e-9 ? 0 : g) + "</text>";
      }
      const double v_lo = v_hi - kPanel / s;
      for (double g = std::ceil(v_lo / step) * step; g <= v_hi; g += step) {
        o += "<line x1=\"" + std::to_string(x0) + "\" y1=\"" + F(py(g)) + "\" x2=\"" +
             std::to_string(x0 + kPanel) + "\" y2=\"" + F(py(g)) + "\"/>";
        labels += "<text x=\"" + std::to_string(x0 - 4) + "\" y=\"" + F(py(g) + 4) +
                  "\" text-anchor=\"end\">" + curation::FormatNumber(std::abs(g) < 1e-9 ? 0 : g) +
                  "</text>";
      }
      o += "</g>\n<g class=\"ws-ticks\" fill=\"#666666\" font-size=\"10\">" + labels + "</g>\n";
      o += "<text x=\"" + std::to_string(x0 + kPanel) + "\" y=\"" +
           std::to_string(y0 + kPanel + 28) + "\" text-anchor=\"end\" fill=\"#666666\">" +
           (view.h == 0 ? "x (m)" : "y (m)") + "</text>\n";

      // Reach: cells shaded in four levels of depth count, merged into horizontal runs.
      const std::map<std::pair<int, int>, int64_t>& cells = proj[e][vi];
      int64_t max_count = 1;
      for (const auto& [cell, n] : cells) max_count = std::max(max_count, n);
      std::map<std::pair<int, int>, int> level;  // (v, h) -> level, so rows iterate in h order
      for (const auto& [cell, n] : cells) {
        const double f = static_cast<double>(n) / static_cast<double>(max_count);
        level[{cell.second, cell.first}] = std::min(3, static_cast<int>(f * 4.0));
      }
      o += "<g class=\"ws-reach\" shape-rendering=\"crispEdges\">";
      for (auto it = level.begin(); it != level.end();) {
        const int vc = it->first.first;
        const int h0 = it->first.second;
        const int lv = it->second;
        int h1 = h0;
        auto next = std::next(it);
        while (next != level.end() && next->first.first == vc && next->first.second == h1 + 1 &&
               next->second == lv) {
          ++h1;
          ++next;
        }
        o += "<rect x=\"" + F(px(h0 * res)) + "\" y=\"" + F(py((vc + 1) * res)) + "\" width=\"" +
             F((h1 - h0 + 1) * res * s) + "\" height=\"" + F(res * s) + "\" fill=\"" +
             kReachFills[lv] + "\"/>";
        it = next;
      }
      o += "</g>\n";
      // Pelvis.
      o += "<path d=\"M" + F(px(0) - 6) + " " + F(py(0)) + "h12M" + F(px(0)) + " " + F(py(0) - 6) +
           "v12\" stroke=\"#000000\" stroke-width=\"1.5\"/>\n";
      // Human targets: in reach first, then outside on top; at most kMaxDrawnPerPanel of each,
      // evenly strided (every point is counted in the numbers).
      for (int pass = 0; pass < 2; ++pass) {
        const bool want_inside = pass == 0;
        int64_t n = 0;
        for (size_t t = 0; t < human.p_R[e].size(); ++t) n += inside[e][t] == want_inside;
        const int64_t stride =
            std::max<int64_t>(1, (n + kMaxDrawnPerPanel - 1) / kMaxDrawnPerPanel);
        o += want_inside ? "<g class=\"ws-in\" fill=\"#1f5fa8\" fill-opacity=\"0.35\">"
                         : "<g class=\"ws-out\" fill=\"#d62728\" fill-opacity=\"0.8\">";
        int64_t k = 0;
        for (size_t t = 0; t < human.p_R[e].size(); ++t) {
          if (inside[e][t] != want_inside) continue;
          if (k++ % stride != 0) continue;
          const Eigen::Vector3d& p = human.p_R[e][t];
          const double cx = std::clamp(px(p(view.h)), x0 + 1.0, x0 + kPanel - 1.0);
          const double cy = std::clamp(py(p(view.v)), y0 + 1.0, y0 + kPanel - 1.0);
          o += "<circle cx=\"" + F(cx) + "\" cy=\"" + F(cy) + "\" r=\"1.8\"/>";
        }
        o += "</g>\n";
      }
      o += "</g>\n";
    }
    o += "</g>\n";
  }
  o += "</svg>\n";
  return o;
}

// ---- the command -------------------------------------------------------------------------

int Run(const Args& args) {
  // The job exactly as a run opens it (plug-ins, their losses and stages included).
  const curation::OpenedJob opened =
      curation::OpenJob(curation::BuiltinRegistries(), {args.job, args.overrides, args.out});
  const curation::JobConfig& job = opened.config;
  const curation::StageRegistry& registry = opened.stages;
  const fs::path out = opened.out_dir;
  if (out.empty()) {
    throw curation::ConfigError(
        {{job.file, 0, "output.dir", "no output folder: set output.dir or --out"}});
  }
  if (job.robot.empty()) {
    throw curation::ConfigError({{job.file, 0, "robot", "the job has no robot to map"}});
  }

  const curation::JobResources& resources = opened.resources;
  const retarget::RobotDescription& robot = *resources.robot;

  const ReachSetup setup = ReadReachSetup(job, registry);
  const retarget::KeypointMap& map = resources.retarget->map;
  const std::vector<int> keypoints = map.ResolveKeypoints(setup.keypoints);
  std::vector<std::string> names, effectors;
  for (const int k : keypoints) {
    names.push_back(map.keypoint(k).name);
    effectors.push_back(map.keypoint(k).robot);
  }
  Check(!keypoints.empty(), "no reach keypoints configured (robot_attributes.reach_keypoints)");

  const auto t0 = std::chrono::steady_clock::now();
  const std::shared_ptr<const filters::ReachabilityMaps> maps =
      filters::ReachabilityMaps::LoadOrBuild(robot, resources.robot_hash, effectors, setup.options,
                                             resources.cache_dir);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fs::path cache_folder = filters::ReachabilityMaps::CacheFolder(
      resources.cache_dir, resources.robot_hash, setup.options, effectors);
  std::cout << "reachability maps: " << (maps->loaded_from_cache() ? "loaded from " : "built into ")
            << cache_folder.string() << " in " << curation::FormatFixed(seconds, 2) << " s ("
            << effectors.size() << " effectors, " << setup.options.samples << " samples, "
            << curation::FormatNumber(setup.options.resolution_m) << " m leaves)\n";

  const HumanTargets human =
      ComputeHumanTargets(opened, map, keypoints, std::max(0, args.sequences));
  std::vector<std::vector<bool>> inside(keypoints.size());
  std::vector<double> fraction(keypoints.size(), 0.0);
  std::vector<bool> any_outside(static_cast<size_t>(human.frames), false);
  const fs::path dir = out / "workspace";
  json effector_rows = json::array();
  for (size_t e = 0; e < keypoints.size(); ++e) {
    int64_t outside = 0;
    for (size_t t = 0; t < human.p_R[e].size(); ++t) {
      const bool in = maps->Reachable(static_cast<int>(e), human.p_R[e][t]);
      inside[e].push_back(in);
      if (!in) {
        ++outside;
        any_outside[t] = true;
      }
    }
    fraction[e] = human.frames > 0 ? static_cast<double>(outside) / human.frames : 0.0;
    const std::string bt = effectors[e] + ".bt";
    maps->WriteBt(static_cast<int>(e), dir / bt);
    effector_rows.push_back({{"keypoint", names[e]},
                             {"point", effectors[e]},
                             {"bt", bt},
                             {"leaves", maps->tree(static_cast<int>(e)).getNumLeafNodes()},
                             {"frames", human.frames},
                             {"outside", outside},
                             {"fraction_outside", fraction[e]}});
  }
  const int64_t any =
      static_cast<int64_t>(std::count(any_outside.begin(), any_outside.end(), true));
  const json summary = {
      {"robot", robot.name},
      {"robot_hash", resources.robot_hash},
      {"cache_key",
       filters::ReachabilityMaps::CacheKey(resources.robot_hash, setup.options, effectors)},
      {"keypoint_map", fs::path(resources.retarget->keypoint_map_file).filename().string()},
      {"options",
       {{"samples", setup.options.samples},
        {"resolution_m", setup.options.resolution_m},
        {"tolerance_m", setup.options.tolerance_m},
        {"seed", setup.options.seed}}},
      {"sequences", human.ids},
      {"skipped_sequences", human.skipped},
      {"frames", human.frames},
      {"non_finite_frames", human.non_finite},
      {"frames_any_outside", any},
      {"fraction_any_outside", human.frames > 0 ? static_cast<double>(any) / human.frames : 0.0},
      {"effectors", effector_rows}};
  io::WriteFileAtomically(dir / "workspace.svg", RenderSvg(*maps, names, human, inside, fraction));
  io::WriteFileAtomically(dir / "workspace.json", summary.dump(2) + "\n");

  for (size_t e = 0; e < keypoints.size(); ++e) {
    std::cout << "  " << names[e] << " (" << effectors[e]
              << "): " << curation::FormatFixed(100.0 * fraction[e], 1) << " % of " << human.frames
              << " frames outside, " << (dir / (effectors[e] + ".bt")).string() << "\n";
  }
  for (const json& s : human.skipped) {
    std::cout << "  skipped " << s["id"].get<std::string>() << ": "
              << s["reason"].get<std::string>() << "\n";
  }
  std::cout << (dir / "workspace.svg").string() << "\n";
  if (curation::IsRunFolder(curation::RunLayout{out})) {
    std::cout << "run `ikeer report " << out.string() << "` to show it in the run report\n";
  }
  return cli::kExitOk;
}

cli::Action Setup(CLI::App* sub) {
  auto args = std::make_shared<Args>();
  sub->add_option("job", args->job, "job file (YAML)")->required();
  sub->add_option("--out,-o", args->out, "output folder (default: the job's output.dir)");
  sub->add_option("--sequences,-n", args->sequences,
                  "human targets from the first N sequences of the corpus")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--set", args->overrides, "override a config key (as in `ikeer run`)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  return [args]() -> int {
    try {
      return Run(*args);
    } catch (const curation::ConfigError& e) {
      std::cerr << "ikeer workspace: " << e.what() << "\n";
      return cli::kExitConfigError;
    }
  };
}

}  // namespace

IKEER_COMMAND("workspace",
              "Write the robot's reachability maps (.bt) and a picture of the human's vs the "
              "robot's wrist reach (OUT/workspace)",
              Setup);
