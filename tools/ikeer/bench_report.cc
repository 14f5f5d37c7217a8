#include "tools/ikeer/bench_report.h"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include "io/format_fixed.h"

namespace ikeer::bench {
namespace {

using json = nlohmann::ordered_json;

// The figures of one or more corpus sizes taken together (sums of frames and seconds).
struct Figures {
  int64_t frames = 0;
  StageBenchResult stages;
  double pipe1_wall = 0, pipe2_wall = 0, pipe1_cpu = 0, pipe2_cpu = 0;
  double plain_wall = 0;        // pipeline_1_plain, summed over the sizes it ran on
  int64_t plain_frames = 0;     // ... and their frames
  double rss1 = 0, rss2 = 0;    // maxima
  bool rss_near_floor = false;  // a child's peak within 5 % of the RSS it inherited
  int64_t pipe_failures = 0;    // child runs that did not exit 0
  CostUnit unit;                // summed evaluations and CPU time

  void Add(const SizeResult& s) {
    frames += s.frames;
    stages.Add(s.stages);
    unit.evaluations += s.unit.evaluations;
    unit.cpu_s += s.unit.cpu_s;
    unit.keypoints = s.unit.keypoints;
    pipe1_wall += s.pipeline_1.wall_s;
    if (s.pipeline_1_plain.exit_code >= 0) {
      plain_wall += s.pipeline_1_plain.wall_s;
      plain_frames += s.frames;
    }
    pipe2_wall += s.pipeline_2.wall_s;
    pipe1_cpu += s.pipeline_1.cpu_s();
    pipe2_cpu += s.pipeline_2.cpu_s();
    rss1 = std::max(rss1, s.pipeline_1.peak_rss_mb);
    rss2 = std::max(rss2, s.pipeline_2.peak_rss_mb);
    for (const ChildRun* run : {&s.pipeline_1, &s.pipeline_2}) {
      rss_near_floor = rss_near_floor || run->peak_rss_mb <= 1.05 * run->parent_rss_mb;
    }
    pipe_failures += (s.pipeline_1.exit_code != 0) + (s.pipeline_2.exit_code != 0);
  }

  static double Rate(double n, double seconds) { return seconds > 0 ? n / seconds : 0.0; }
  double pipeline_fps_per_core() const { return Rate(static_cast<double>(frames), pipe1_wall); }
  double pipeline_fps_2_threads() const { return Rate(static_cast<double>(frames), pipe2_wall); }
  double pipeline_cpu_fps_1() const { return Rate(static_cast<double>(frames), pipe1_cpu); }
  double pipeline_cpu_fps_2() const { return Rate(static_cast<double>(frames), pipe2_cpu); }
  double scaling() const { return pipe2_wall > 0 ? pipe1_wall / pipe2_wall : 0.0; }
  double plain_fps() const { return Rate(static_cast<double>(plain_frames), plain_wall); }
  // Frames/s with the feasibility terms over without, on the same sizes; 0 when not measured.
  double feasibility_ratio() const {
    if (plain_frames != frames || plain_wall <= 0 || pipe1_wall <= 0) return 0.0;
    return plain_wall / pipe1_wall;
  }
  double kdl_ratio() const {
    return stages.kdl.fps() > 0 ? stages.ik_init.fps() / stages.kdl.fps() : 0.0;
  }
  double kdl_ratio_cpu() const {
    return stages.kdl.fps_cpu() > 0 ? stages.ik_init.fps_cpu() / stages.kdl.fps_cpu() : 0.0;
  }
  // CPU seconds per frame of a rate in frames per CPU second, in cost units (bench_unit.h).
  double Units(double fps_cpu) const { return fps_cpu > 0 ? unit.Units(1.0 / fps_cpu) : 0.0; }
  double kdl_frac(int64_t n) const {
    return stages.kdl.solves > 0 ? static_cast<double>(n) / static_cast<double>(stages.kdl.solves)
                                 : 0.0;
  }
};

json FiguresJson(const Figures& f) {
  const StageBenchResult& s = f.stages;
  json j;
  j["frames"] = f.frames;
  j["ik_init_fps_per_core"] = s.ik_init.fps();
  j["ik_init_fps_per_core_cpu"] = s.ik_init.fps_cpu();
  j["refine_fps_per_core"] = s.refine.fps();
  j["refine_fps_per_core_cpu"] = s.refine.fps_cpu();
  j["pipeline_fps_per_core"] = f.pipeline_fps_per_core();
  j["pipeline_fps_2_threads"] = f.pipeline_fps_2_threads();
  j["pipeline_fps_per_core_2_threads"] = f.pipeline_fps_2_threads() / 2.0;
  j["pipeline_fps_per_core_without_feasibility"] = f.plain_fps();
  j["pipeline_feasibility_ratio"] = f.feasibility_ratio();
  j["pipeline_scaling_2_threads"] = f.scaling();
  j["pipeline_fps_per_cpu_second_1_thread"] = f.pipeline_cpu_fps_1();
  j["pipeline_fps_per_cpu_second_2_threads"] = f.pipeline_cpu_fps_2();
  j["pipeline_wall_s_1_thread"] = f.pipe1_wall;
  j["pipeline_wall_s_2_threads"] = f.pipe2_wall;
  j["pipeline_failed_runs"] = f.pipe_failures;
  j["kdl_ik_fps_per_core"] = s.kdl.fps();
  j["kdl_ik_fps_per_core_cpu"] = s.kdl.fps_cpu();
  j["ik_init_over_kdl_fps_ratio"] = f.kdl_ratio();
  j["ik_init_over_kdl_fps_ratio_cpu"] = f.kdl_ratio_cpu();
  j["kdl_pos_err_mean_m"] = s.kdl.pos_err_mean_m();
  j["kdl_pos_err_max_m"] = s.kdl.pos_err_max_m;
  j["kdl_rot_err_mean_rad"] = s.kdl.rot_err_mean_rad();
  j["kdl_rot_err_max_rad"] = s.kdl.rot_err_max_rad;
  j["kdl_iterations_mean"] = s.kdl.iterations_mean();
  j["kdl_failure_frac"] = f.kdl_frac(s.kdl.failures);
  j["kdl_out_of_limits_frac"] = f.kdl_frac(s.kdl.out_of_limits);
  j["ik_init_limb_pos_err_mean_m"] = s.kdl.ik_init_pos_err_mean_m();
  j["ik_init_limb_rot_err_mean_rad"] = s.kdl.ik_init_rot_err_mean_rad();
  j["ik_init_sequences"] = s.ik_init.sequences;
  j["refine_sequences"] = s.refine.sequences;
  j["stage_failures"] = s.ik_init.failed + s.refine.failed + s.unprepared;
  // Machine-independent costs: CPU time per frame in units of one FK + keypoint Jacobians.
  j["cost_unit_us"] = 1e6 * f.unit.seconds();
  j["cost_unit_keypoints"] = f.unit.keypoints;
  j["cost_per_frame_units"] = {{"ik_init", f.Units(s.ik_init.fps_cpu())},
                               {"ikeer_refine", f.Units(s.refine.fps_cpu())},
                               {"pipeline_1_thread", f.Units(f.pipeline_cpu_fps_1())},
                               {"pipeline_2_threads", f.Units(f.pipeline_cpu_fps_2())},
                               {"kdl_lma_4_limbs", f.Units(s.kdl.fps_cpu())}};
  return j;
}

std::string Grouped(double v) {
  if (!std::isfinite(v)) return "n/a";
  std::string digits = std::to_string(static_cast<long long>(std::llround(v)));
  std::string out;
  const int n = static_cast<int>(digits.size());
  for (int i = 0; i < n; ++i) {
    out += digits[static_cast<size_t>(i)];
    if (digits[static_cast<size_t>(i)] != '-' && (n - 1 - i) % 3 == 0 && i != n - 1) out += ',';
  }
  return out;
}

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  return io::FormatFixed(v, decimals);
}

std::string Pad(const std::string& s, size_t width, bool right) {
  if (s.size() >= width) return s;
  const std::string fill(width - s.size(), ' ');
  return right ? fill + s : s + fill;
}

std::string Verdict(bool met) { return met ? "  met" : "  NOT met"; }

}  // namespace

MachineInfo ReadMachineInfo() {
  MachineInfo m;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) m.nproc = CPU_COUNT(&set);
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    m.cpu_model = line.substr(line.find_first_not_of(" \t", colon + 1));
    break;
  }
  std::ifstream loadavg("/proc/loadavg");
  loadavg >> m.load_1m;
  return m;
}

std::string FormatBenchReport(const BenchReport& r) {
  std::vector<Figures> columns;
  Figures all;
  for (const SizeResult& s : r.sizes) {
    Figures f;
    f.Add(s);
    columns.push_back(f);
    all.Add(s);
  }
  columns.push_back(all);

  std::ostringstream out;
  out << "ikeer bench (ikeer " << IKEER_VERSION << ") on " << r.machine.nproc << " CPU(s), "
      << (r.machine.cpu_model.empty() ? "unknown CPU" : r.machine.cpu_model) << ", load "
      << Fixed(r.machine.load_1m, 2) << " at start\n";
  out << "job " << r.job_file << ":";
  for (size_t i = 0; i < r.job_stages.size(); ++i) out << (i ? " -> " : " ") << r.job_stages[i];
  out << "\n";
  out << "corpus: demo, clean, " << Fixed(r.seconds, 0) << " s per sequence, seed " << r.seed
      << "; ikeer_refine with " << (r.refine_from_job ? "the job's" : "its default")
      << " parameters\n";
  out << "KDL peer: ChainIkSolverPos_LMA (defaults) on";
  for (const KdlLimbInfo& l : r.kdl_limbs) {
    out << " " << l.base_link << "->" << l.tip_link << " (" << l.joints << ")";
  }
  out << "\n\n";

  const size_t label_w = 40, cell_w = 13;
  std::vector<std::string> header = {""};
  for (const SizeResult& s : r.sizes) header.push_back(std::to_string(s.sequences) + " seq");
  header.push_back("all");
  std::vector<std::string> frames_row = {"frames"};
  for (const Figures& f : columns) frames_row.push_back(Grouped(static_cast<double>(f.frames)));

  auto row = [&](const std::vector<std::string>& cells, const std::string& target) {
    out << Pad(cells[0], label_w, false);
    for (size_t i = 1; i < cells.size(); ++i) out << Pad(cells[i], cell_w, true);
    out << target << "\n";
  };
  auto figure = [&](const std::string& label, const std::function<std::string(const Figures&)>& fn,
                    const std::string& target = "") {
    std::vector<std::string> cells = {label};
    for (const Figures& f : columns) cells.push_back(fn(f));
    row(cells, target);
  };
  auto target = [](const std::string& text, bool met) {
    return "   target " + text + Verdict(met);
  };

  row(header, "");
  row(frames_row, "");
  figure(
      "ik_init frames/s per core (wall)",
      [](const Figures& f) { return Grouped(f.stages.ik_init.fps()); },
      target(">= " + Grouped(kIkInitTargetFpsPerCore),
             all.stages.ik_init.fps() >= kIkInitTargetFpsPerCore));
  figure("ik_init frames/s per core (CPU time)",
         [](const Figures& f) { return Grouped(f.stages.ik_init.fps_cpu()); });
  figure("ikeer_refine frames/s per core (wall)",
         [](const Figures& f) { return Grouped(f.stages.refine.fps()); });
  figure("ikeer_refine frames/s per core (CPU time)",
         [](const Figures& f) { return Grouped(f.stages.refine.fps_cpu()); });
  figure(
      "pipeline 1 thread: frames/s (per core)",
      [](const Figures& f) { return Grouped(f.pipeline_fps_per_core()); },
      target(">= " + Grouped(kPipelineTargetFpsPerCore),
             all.pipeline_fps_per_core() >= kPipelineTargetFpsPerCore));
  figure("pipeline 1 thread w/o feasibility terms",
         [](const Figures& f) { return f.plain_fps() > 0 ? Grouped(f.plain_fps()) : "-"; });
  figure(
      "  with / without (frames/s)",
      [](const Figures& f) {
        return f.feasibility_ratio() > 0 ? Fixed(f.feasibility_ratio(), 2) + "x" : "-";
      },
      target(">= " + Fixed(kFeasibilityCostTargetRatio, 2) + "x",
             all.feasibility_ratio() >= kFeasibilityCostTargetRatio));
  figure("pipeline 2 threads: frames/s",
         [](const Figures& f) { return Grouped(f.pipeline_fps_2_threads()); });
  figure("pipeline 2 threads: frames/s per core",
         [](const Figures& f) { return Grouped(f.pipeline_fps_2_threads() / 2.0); });
  figure("pipeline scaling 1 -> 2 threads",
         [](const Figures& f) { return Fixed(f.scaling(), 2) + "x"; });
  figure("pipeline frames per CPU second, 1 / 2 thr", [](const Figures& f) {
    return Grouped(f.pipeline_cpu_fps_1()) + "/" + Grouped(f.pipeline_cpu_fps_2());
  });
  figure("pipeline peak RSS, 1 thread (MiB)", [](const Figures& f) { return Fixed(f.rss1, 1); });
  figure(
      "pipeline peak RSS, 2 threads (MiB)", [](const Figures& f) { return Fixed(f.rss2, 1); },
      target("< " + Grouped(kPeakRssTargetMb), all.rss2 < kPeakRssTargetMb));
  figure("cost unit: FK + keypoint Jacobians (us)",
         [](const Figures& f) { return Fixed(1e6 * f.unit.seconds(), 2); });
  figure("ik_init cost per frame (units)",
         [](const Figures& f) { return Fixed(f.Units(f.stages.ik_init.fps_cpu()), 1); });
  figure("ikeer_refine cost per frame (units)",
         [](const Figures& f) { return Fixed(f.Units(f.stages.refine.fps_cpu()), 1); });
  figure("pipeline cost per frame, 1 / 2 thr (units)", [](const Figures& f) {
    return Fixed(f.Units(f.pipeline_cpu_fps_1()), 0) + "/" +
           Fixed(f.Units(f.pipeline_cpu_fps_2()), 0);
  });
  figure("KDL LMA cost per frame, 4 limbs (units)",
         [](const Figures& f) { return Fixed(f.Units(f.stages.kdl.fps_cpu()), 1); });
  figure("KDL LMA frames/s per core (wall, 4 limbs)",
         [](const Figures& f) { return Grouped(f.stages.kdl.fps()); });
  figure("KDL LMA frames/s per core (CPU time)",
         [](const Figures& f) { return Grouped(f.stages.kdl.fps_cpu()); });
  figure("ik_init / KDL speed, wall / CPU time", [](const Figures& f) {
    return Fixed(f.kdl_ratio(), 2) + "/" + Fixed(f.kdl_ratio_cpu(), 2);
  });
  figure("KDL limb position error mean/max (mm)", [](const Figures& f) {
    return Fixed(1e3 * f.stages.kdl.pos_err_mean_m(), 3) + "/" +
           Fixed(1e3 * f.stages.kdl.pos_err_max_m, 3);
  });
  figure("KDL limb rotation error mean (deg)",
         [](const Figures& f) { return Fixed(f.stages.kdl.rot_err_mean_rad() * 180.0 / M_PI, 3); });
  figure("KDL solves failed / out of URDF limits", [](const Figures& f) {
    return Fixed(100.0 * f.kdl_frac(f.stages.kdl.failures), 1) + "%/" +
           Fixed(100.0 * f.kdl_frac(f.stages.kdl.out_of_limits), 1) + "%";
  });
  figure("ik_init limb position error mean (mm)",
         [](const Figures& f) { return Fixed(1e3 * f.stages.kdl.ik_init_pos_err_mean_m(), 3); });
  figure("ik_init limb rotation error mean (deg)", [](const Figures& f) {
    return Fixed(f.stages.kdl.ik_init_rot_err_mean_rad() * 180.0 / M_PI, 3);
  });

  out << "\nframes/s per core: single thread; pipeline = `ikeer run` as a child process (wall "
         "from the parent,\npeak RSS from wait4), fresh output folder per run. KDL solves each "
         "limb alone for its end pose\n(no limits, no other keypoints); ik_init solves the whole "
         "body for all the map's weighted keypoints.\nunits: CPU time per frame / CPU time of one "
         "FK pass + "
         "the map's keypoint Jacobians, timed in the\nsame run (bench_unit.h): a cost that does "
         "not move with the machine or its load, unlike frames/s.\n";
  if (all.rss_near_floor) {
    out << "warning: a pipeline run's peak RSS is within 5 % of the bench's own RSS when it "
           "forked it\n(bench_rss_mb_at_fork), which the child inherits: that figure is only an "
           "upper bound.\n";
  }
  if (all.pipe_failures > 0) {
    out << "warning: " << all.pipe_failures << " pipeline run(s) did not exit 0 (see the logs)\n";
  }
  const int64_t stage_failures =
      all.stages.ik_init.failed + all.stages.refine.failed + all.stages.unprepared;
  if (stage_failures > 0) {
    out << "warning: " << stage_failures
        << " sequence(s) were not kept by a timed stage or its preparation\n";
  }
  return out.str();
}

json BenchReportJson(const BenchReport& r) {
  Figures all;
  for (const SizeResult& s : r.sizes) all.Add(s);
  json j;
  j["ikeer_version"] = IKEER_VERSION;
  j["machine"] = {{"nproc", r.machine.nproc},
                  {"cpu_model", r.machine.cpu_model},
                  {"load_average_1m_at_start", r.machine.load_1m}};
  j["job"] = {{"file", r.job_file},
              {"stages", r.job_stages},
              {"refine_params", r.refine_from_job ? "job" : "defaults"}};
  std::vector<int> sizes;
  for (const SizeResult& s : r.sizes) sizes.push_back(s.sequences);
  j["corpus"] = {{"generator", "ikeer make-demo-corpus"},
                 {"sizes", sizes},
                 {"seconds", r.seconds},
                 {"seed", r.seed},
                 {"defect_fraction", 0.0}};
  const json totals = FiguresJson(all);
  for (const auto& [key, value] : totals.items()) j[key] = value;
  json rss2 = json::object(), rss1 = json::object(), parent = json::object();
  json per_size = json::object();
  for (const SizeResult& s : r.sizes) {
    const std::string key = std::to_string(s.sequences);
    rss2[key] = s.pipeline_2.peak_rss_mb;
    rss1[key] = s.pipeline_1.peak_rss_mb;
    parent[key] = std::max(s.pipeline_1.parent_rss_mb, s.pipeline_2.parent_rss_mb);
    Figures f;
    f.Add(s);
    json one = {{"sequences", s.sequences}};
    const json figures = FiguresJson(f);
    for (const auto& [k, v] : figures.items()) one[k] = v;
    one["peak_rss_mb"] = s.pipeline_2.peak_rss_mb;
    one["peak_rss_mb_1_thread"] = s.pipeline_1.peak_rss_mb;
    per_size[key] = one;
  }
  j["peak_rss_mb"] = rss2;
  j["peak_rss_mb_1_thread"] = rss1;
  j["bench_rss_mb_at_fork"] = parent;
  j["kdl_limbs"] = json::array();
  for (const KdlLimbInfo& l : r.kdl_limbs) {
    j["kdl_limbs"].push_back({{"keypoint", l.keypoint},
                              {"base_link", l.base_link},
                              {"tip_link", l.tip_link},
                              {"joints", l.joints}});
  }
  j["per_size"] = per_size;
  j["targets"] = {{"pipeline_fps_per_core", kPipelineTargetFpsPerCore},
                  {"ik_init_fps_per_core", kIkInitTargetFpsPerCore},
                  {"peak_rss_mb", kPeakRssTargetMb}};
  j["targets_met"] = {
      {"pipeline_fps_per_core", all.pipeline_fps_per_core() >= kPipelineTargetFpsPerCore},
      {"ik_init_fps_per_core", all.stages.ik_init.fps() >= kIkInitTargetFpsPerCore},
      {"peak_rss_mb", all.rss2 < kPeakRssTargetMb}};
  return j;
}

}  // namespace ikeer::bench
