// `ikeer bench`'s in-process stage timings: the job's own `ik_init` and `ikeer_refine` stages
// (and the KDL peer on ik_init's targets) run single-threaded on every sequence of a corpus,
// each sequence first carried through `load` and `human_fk` untimed.
//
//   StageBench bench(job_file, corpus_dir, scratch_dir);
//   const StageBenchResult r = bench.Run();
//   r.ik_init.fps();  r.refine.fps_cpu();  r.kdl.fps();
//
// The job file is loaded as `ikeer run` loads it (plug-ins, validation, resources), with
// `corpus.path` overridden. Each of the four stages takes the job's parameters when the job
// lists it (the first entry with that stage name), else its defaults — so `ikeer_refine` is
// timed with its defaults when the job does not run it. The sequences are the job's corpus
// selection, processed one at a time (memory holds one sequence).
//
// Timing: steady_clock (wall) and CLOCK_THREAD_CPUTIME_ID (CPU) around each Process() call;
// on a shared machine the CPU figure is the steadier of the two. ik_init's time includes its
// own contact detection, scaling and target construction; refine's likewise.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tools/ikeer/bench_kdl.h"
#include "tools/ikeer/bench_unit.h"

namespace ikeer::bench {

struct StageTiming {
  int64_t sequences = 0;  // processed and kept
  int64_t frames = 0;     // their frames
  int64_t failed = 0;     // sequences the stage did not keep (not timed in the figures)
  double wall_s = 0.0;
  double cpu_s = 0.0;

  double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0; }
  double fps_cpu() const { return cpu_s > 0 ? static_cast<double>(frames) / cpu_s : 0.0; }
  void Add(const StageTiming& other);
};

struct StageBenchResult {
  StageTiming ik_init;
  StageTiming refine;
  KdlPeerStats kdl;
  int64_t unprepared = 0;  // sequences that load / human_fk did not keep (skipped)
  void Add(const StageBenchResult& other);
};

class StageBench {
 public:
  // Loads the job and builds the stages; `scratch` is the output / cache folder handed to the
  // stages' resources. Throws ConfigError (job problems) or Error.
  StageBench(const std::string& job_file, const std::filesystem::path& corpus,
             const std::filesystem::path& scratch);
  ~StageBench();
  StageBench(const StageBench&) = delete;
  StageBench& operator=(const StageBench&) = delete;

  StageBenchResult Run();

  bool refine_from_job() const;                 // the job lists ikeer_refine
  std::vector<std::string> job_stages() const;  // the job's stage names, in order
  std::vector<KdlLimbInfo> kdl_limbs() const;
  // One FK + keypoint-Jacobian evaluation of the job's robot and map, timed now (bench_unit.h).
  CostUnit MeasureUnit() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ikeer::bench
