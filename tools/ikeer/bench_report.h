// `ikeer bench`'s figures: what one bench run measured (per corpus size and over all sizes), the
// machine it ran on, the readable table it prints and the JSON it writes with --json.
//
// JSON (nlohmann ordered, fixed key order, no dates): the headline keys at the top level
// — ik_init_fps_per_core, refine_fps_per_core, pipeline_fps_per_core, pipeline_fps_2_threads,
// kdl_ik_fps_per_core (over all sizes: total frames / total seconds) and peak_rss_mb (an object
// per corpus size, 2 threads, MiB) — then the supporting figures (CPU-time rates, scaling, KDL's
// errors, ik_init's on the same limbs), the same figures per size under "per_size", the targets,
// the machine (nproc, CPU model), the ikeer version and the job.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/ikeer/bench_kdl.h"
#include "tools/ikeer/bench_process.h"
#include "tools/ikeer/bench_stages.h"

namespace ikeer::bench {

// The targets (printed and written, never asserted).
inline constexpr double kPipelineTargetFpsPerCore = 1000.0;
inline constexpr double kIkInitTargetFpsPerCore = 5000.0;
inline constexpr double kPeakRssTargetMb = 1024.0;
// Pipeline frames/s with the feasibility terms over the same pipeline without them (issue #13).
inline constexpr double kFeasibilityCostTargetRatio = 0.7;

// What "without the feasibility terms" means: the `--set` overrides that switch off ik_init's
// self-collision rows, the refinement's self-collision loss and the foot_contact loss's swing
// clearance (the terms issue #13 added to the objective), everything else as the job has it.
inline const std::vector<std::string> kPlainOverrides = {
    "stages.ik_init.params.self_collision_weight=0",
    "stages.ikeer_refine.params.losses.self_collision.weight=0",
    "stages.ikeer_refine.params.losses.foot_contact.params.swing_clearance_m=0"};

struct MachineInfo {
  int nproc = 0;          // CPUs this process may run on (what `nproc` prints)
  std::string cpu_model;  // /proc/cpuinfo "model name" of the first CPU
  double load_1m = 0.0;   // /proc/loadavg when the bench started (the machine may be shared)
};
MachineInfo ReadMachineInfo();

struct SizeResult {
  int sequences = 0;
  int64_t frames = 0;   // motion frames in the corpus (its defects.json)
  ChildRun pipeline_1;  // `ikeer run --threads 1`
  ChildRun pipeline_2;  // `ikeer run --threads 2`
  // `ikeer run --threads 1` without the feasibility terms (kPlainOverrides); not run (exit
  // code -1) when the job's refinement lacks them.
  ChildRun pipeline_1_plain;
  StageBenchResult stages;
  CostUnit unit;  // one FK + keypoint Jacobians, timed beside the stages (bench_unit.h)
};

struct BenchReport {
  MachineInfo machine;
  std::string job_file;
  std::vector<std::string> job_stages;
  bool refine_from_job = false;
  std::vector<KdlLimbInfo> kdl_limbs;
  double seconds = 0.0;  // motion length of every sequence
  uint64_t seed = 0;
  std::vector<SizeResult> sizes;
};

// The readable table (per size, all sizes, targets) with a few lines of context.
std::string FormatBenchReport(const BenchReport& report);

nlohmann::ordered_json BenchReportJson(const BenchReport& report);

}  // namespace ikeer::bench
