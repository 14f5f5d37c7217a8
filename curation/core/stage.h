// The stage interface: one step of the curation graph, applied to one sequence at a time.
//
// A stage reads what earlier stages left in the `Sequence` record, adds its own results and
// returns Keep, Drop (a reason code, the details and the metrics that led to it) or Fail (an
// error; the run goes on with the next sequence). The engine records the outcome, times it and
// stops the sequence at the first Drop/Fail.
//
// Lifecycle and thread-safety: the engine creates one instance of each stage *per worker
// thread* through `StageInfo::create`, so a stage may keep mutable scratch space (a Ceres
// problem, FK workspaces) as members without locks. Shared read-only state (the robot model,
// the body model, precomputed maps) comes from `JobResources`, which outlives every stage and
// must only be read. `Process` must be deterministic: the same record in gives the same
// record out, whatever thread runs it.
//
// Writing a stage (also from a plug-in, see plugin.h):
//
//   class MinFrames : public Stage {
//    public:
//     explicit MinFrames(const Params& p) : min_(p.GetInt("min_frames")) {}
//     StageResult Process(Sequence& seq) override {
//       if (seq.frames() < min_) return StageResult::Drop("too_short", "...", {{"frames", ...}});
//       return StageResult::Keep();
//     }
//    private:
//     const int64_t min_;
//   };
//   registry.Register({"min_frames", "drop short sequences",
//                      ParamDecls().Int("min_frames", 60, 1, 1000000, "shortest kept (frames)"),
//                      [](const Params& p, const JobResources&) {
//                        return std::make_unique<MinFrames>(p); }});
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "curation/core/job_resources.h"
#include "curation/core/params.h"
#include "curation/core/sequence.h"

namespace ikeer::curation {

struct StageResult {
  Decision decision = Decision::kKeep;
  std::string reason;
  std::string details;
  Metrics metrics;
  // For a Drop whose cause is local in time (a one-second glitch, a stretch of floating): the
  // frames at fault, sorted and disjoint (frame_ranges.h builds them from a per-frame mask).
  // Under the job's `trim` policy the engine cuts these out and keeps the clean pieces that are
  // long enough instead of losing the whole sequence; empty = the whole sequence is at fault.
  std::vector<FrameRange> bad_frames = {};

  StageResult&& WithBadFrames(std::vector<FrameRange> ranges) && {
    bad_frames = std::move(ranges);
    return std::move(*this);
  }

  static StageResult Keep(Metrics metrics = {}) {
    return {Decision::kKeep, "", "", std::move(metrics)};
  }
  static StageResult Drop(std::string reason, std::string details, Metrics metrics = {}) {
    return {Decision::kDrop, std::move(reason), std::move(details), std::move(metrics)};
  }
  static StageResult Fail(std::string reason, std::string message, Metrics metrics = {}) {
    return {Decision::kFail, std::move(reason), std::move(message), std::move(metrics)};
  }
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual StageResult Process(Sequence& seq) = 0;
};

using StageFactory =
    std::function<std::unique_ptr<Stage>(const Params& params, const JobResources& resources)>;

struct StageInfo {
  std::string name;  // registry key, e.g. "human_plausibility"
  std::string doc;   // one line for `ikeer stages`
  ParamDecls params;
  StageFactory create;
  // Stages this one needs by default when a job does not say (e.g. ik_init needs human_fk).
  std::vector<std::string> default_needs = {};
  // Optional checks of the resolved parameters that the declarations cannot express (e.g. the
  // entries of a list-of-mappings parameter). Called by the job-config loader right after the
  // parameters are resolved, before any work starts; problems go to `diagnostics` with their
  // key path (and line when known).
  // `extensions`: the job's extension points (e.g. the loss registry; null in unit tests).
  std::function<void(const Params& params, const std::string& where, const Extensions* extensions,
                     Diagnostics* diagnostics)>
      validate = {};
  // The per-sequence products (Sequence record members, see products.h) the stage reads and
  // the ones it writes. The job loader refuses, before any work, a job in which a stage needs
  // a product that no stage before it makes.
  std::vector<std::string> needs_products = {};
  std::vector<std::string> makes_products = {};
};

}  // namespace ikeer::curation
