#include "tools/ikeer/bench_stages.h"

#include <time.h>

#include <chrono>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/stage.h"
#include "curation/core/stage_registry.h"
#include "curation/job_config.h"
#include "curation/runner.h"
#include "io/error.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"

namespace ikeer::bench {
namespace {

namespace fs = std::filesystem;
using curation::Decision;
using curation::Params;
using curation::Sequence;

constexpr char kLoad[] = "load";
constexpr char kHumanFk[] = "human_fk";
constexpr char kTargets[] = "retarget_targets";
constexpr char kIkInit[] = "ik_init";
constexpr char kRefine[] = "ikeer_refine";

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Runs one stage on `seq`, adding its time to `timing` when it keeps the sequence.
bool TimedProcess(curation::Stage* stage, Sequence* seq, StageTiming* timing) {
  const double cpu0 = ThreadCpuSeconds();
  const auto wall0 = std::chrono::steady_clock::now();
  const curation::StageResult r = stage->Process(*seq);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu = ThreadCpuSeconds() - cpu0;
  if (r.decision != Decision::kKeep) {
    ++timing->failed;
    return false;
  }
  ++timing->sequences;
  timing->frames += seq->frames();
  timing->wall_s += wall;
  timing->cpu_s += cpu;
  return true;
}

}  // namespace

void StageTiming::Add(const StageTiming& o) {
  sequences += o.sequences;
  frames += o.frames;
  failed += o.failed;
  wall_s += o.wall_s;
  cpu_s += o.cpu_s;
}

void StageBenchResult::Add(const StageBenchResult& o) {
  ik_init.Add(o.ik_init);
  refine.Add(o.refine);
  kdl.Add(o.kdl);
  unprepared += o.unprepared;
}

struct StageBench::Impl {
  curation::OpenedJob opened;
  const curation::JobConfig& job = opened.config;
  const curation::StageRegistry& registry = opened.stages;
  bool refine_from_job = false;
  std::unique_ptr<curation::Stage> load, human_fk, targets, ik_init, refine;
  std::unique_ptr<KdlLimbPeer> kdl;

  // The job's parameters for `stage` (its first entry), or the stage's defaults.
  Params ParamsFor(const std::string& stage, bool* from_job = nullptr) const {
    for (const curation::StageConfig& s : job.stages) {
      if (s.stage == stage) {
        if (from_job != nullptr) *from_job = true;
        return s.params;
      }
    }
    const curation::StageInfo* info = registry.Find(stage);
    if (info == nullptr) throw Error("bench: no stage '" + stage + "' is registered");
    return curation::DefaultParams(info->params);
  }

  std::unique_ptr<curation::Stage> Make(const std::string& stage, const Params& p) const {
    return registry.Find(stage)->create(p, opened.resources);
  }

  Impl(const std::string& job_file, const fs::path& corpus, const fs::path& scratch)
      : opened(
            curation::OpenJob(curation::BuiltinRegistries(),
                              {job_file, {"corpus.path=" + corpus.string()}, scratch.string()})) {
    if (job.robot.empty()) throw Error("bench: job " + job.file + " has no robot");
    load = Make(kLoad, ParamsFor(kLoad));
    human_fk = Make(kHumanFk, ParamsFor(kHumanFk));
    targets = Make(kTargets, ParamsFor(kTargets));
    ik_init = Make(kIkInit, ParamsFor(kIkInit));
    refine = Make(kRefine, ParamsFor(kRefine, &refine_from_job));
    kdl = std::make_unique<KdlLimbPeer>(*opened.resources.robot, opened.resources.retarget->map);
  }

  StageBenchResult Run() {
    StageBenchResult result;
    for (const io::SequenceRef& ref : opened.SelectSequences()) {
      Sequence seq;
      seq.ref = ref;
      if (load->Process(seq).decision != Decision::kKeep ||
          human_fk->Process(seq).decision != Decision::kKeep ||
          targets->Process(seq).decision != Decision::kKeep) {
        ++result.unprepared;
        continue;
      }
      if (!TimedProcess(ik_init.get(), &seq, &result.ik_init)) continue;
      // The KDL peer on the same targets as ik_init.
      result.kdl.Add(kdl->Solve(seq.retarget->targets, seq.robot));
      TimedProcess(refine.get(), &seq, &result.refine);
    }
    return result;
  }
};

StageBench::StageBench(const std::string& job_file, const fs::path& corpus, const fs::path& scratch)
    : impl_(std::make_unique<Impl>(job_file, corpus, scratch)) {}

StageBench::~StageBench() = default;

StageBenchResult StageBench::Run() { return impl_->Run(); }

bool StageBench::refine_from_job() const { return impl_->refine_from_job; }

std::vector<std::string> StageBench::job_stages() const {
  std::vector<std::string> names;
  for (const curation::StageConfig& s : impl_->job.stages) names.push_back(s.stage);
  return names;
}

std::vector<KdlLimbInfo> StageBench::kdl_limbs() const { return impl_->kdl->limbs(); }

CostUnit StageBench::MeasureUnit() const {
  return MeasureCostUnit(*impl_->opened.resources.robot, impl_->opened.resources.retarget->map);
}

}  // namespace ikeer::bench
