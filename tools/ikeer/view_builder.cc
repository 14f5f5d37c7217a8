#include "tools/ikeer/view_builder.h"

#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "curation/core/diagnostics.h"
#include "curation/core/job_resources.h"
#include "curation/core/sequence.h"
#include "curation/html_report.h"
#include "curation/job_config.h"
#include "curation/runner.h"
#include "curation/stages/builtin_stages.h"
#include "filters/collision_model.h"
#include "io/beat2_corpus.h"
#include "io/error.h"
#include "retarget/ground_contact.h"
#include "retarget/human_scaling.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/smplx_body_model.h"
#include "retarget/stages/keypoint_map_path.h"

namespace ikeer::cli {
namespace {

namespace fs = std::filesystem;
using curation::view::ViewHuman;
using curation::view::ViewRobot;
using curation::view::ViewSample;
using curation::view::ViewSeries;
using nlohmann::json;

// ---- the run's job ------------------------------------------------------------------------
// Everything job set-up the viewer needs, in one place (the engine is growing an OpenJob() for
// exactly this; switch over when it lands): the job file recorded in run.json, its robot and
// body model, and the stages that rebuild a sequence's human keypoints.
struct RunJob {
  curation::StageRegistry registry;
  curation::JobConfig job;
  curation::JobResources resources;
  std::shared_ptr<const retarget::RobotDescription> robot;
  std::string problem;  // why the human cannot be recomputed ("" = it can)
  std::string note;     // shown on the page
};

std::unique_ptr<curation::Params> StageParams(const RunJob& r, const std::string& name) {
  for (const curation::StageConfig& s : r.job.stages) {
    if (s.stage == name) return std::make_unique<curation::Params>(s.params);
  }
  const curation::StageInfo* info = r.registry.Find(name);
  if (info == nullptr) return nullptr;
  return std::make_unique<curation::Params>(curation::DefaultParams(info->params));
}

std::unique_ptr<RunJob> OpenRunJob(const fs::path& run_dir, const json& run_info) {
  auto r = std::make_unique<RunJob>();
  const std::string job_file = run_info.value("job_file", "");
  // The run's corpus and body model as run.json records them (a run is often made with
  // --set corpus.path=...), as overrides of the job file (scalars as raw text, lists as YAML).
  std::vector<std::string> overrides;
  const json& config = run_info.value("config", json::object());
  const json& corpus = config.value("corpus", json::object());
  if (corpus.value("path", "") != "")
    overrides.push_back("corpus.path=" + corpus["path"].get<std::string>());
  for (const char* key : {"splits", "speakers", "ids", "exclude_ids"}) {
    const json& v = corpus.value(key, json::array());
    if (v.is_array() && !v.empty())
      overrides.push_back(std::string("corpus.") + key + "=" + v.dump());
  }
  if (corpus.value("limit", 0) > 0) {
    overrides.push_back("corpus.limit=" + std::to_string(corpus["limit"].get<int64_t>()));
  }
  if (config.value("body_model", "") != "") {
    overrides.push_back("human.body_model=" + config["body_model"].get<std::string>());
  }
  curation::RegisterBuiltinStages(&r->registry);
  curation::LoadJobPlugins(job_file, overrides, &r->registry);
  r->job = curation::LoadJobConfig(job_file, overrides, r->registry);
  if (r->job.Hash() != run_info.value("config_hash", "")) {
    r->note = "the job file " + job_file +
              " changed since the run (its config hash differs): the human skeleton is rebuilt "
              "with the job as it is now";
  }
  r->resources.config_dir = r->job.base_dir;
  r->resources.output_dir = run_dir.string();
  r->resources.cache_dir = (run_dir / "cache").string();
  try {
    r->robot =
        std::make_shared<retarget::RobotDescription>(retarget::LoadRobotDescription(r->job.robot));
  } catch (const Error& e) {
    throw curation::ConfigError({{r->job.file, 0, "robot", e.what()}});
  }
  r->resources.robot = r->robot;
  r->resources.robot_hash = retarget::RobotDescriptionHash(*r->robot);
  if (!r->job.body_model.empty()) {
    try {
      r->resources.body_model = std::make_shared<retarget::SmplxBodyModel>(
          retarget::SmplxBodyModel::Load(r->job.body_model));
    } catch (const Error& e) {
      r->problem = e.what();
    }
  }
  return r;
}

// The scaled human targets of one sample, exactly as the retargeting stages build them: the
// job's `load` and `human_fk` on the source sequence, the piece cut out as the engine cuts it
// (SliceSequence), then FootContacts + HumanScaling + ComputeRetargetTargets with the keypoint
// map of the last retargeting stage (ikeer_refine, else ik_init).
class HumanSource {
 public:
  explicit HumanSource(RunJob* job) : job_(job) {
    if (!job_->problem.empty()) return;
    try {
      corpus_ = io::Beat2Corpus::Open(job_->job.corpus.path);
      for (const char* name : {"load", "human_fk"}) {
        const std::unique_ptr<curation::Params> p = StageParams(*job_, name);
        Check(p != nullptr, std::string("stage ") + name + " is not registered");
        stages_.push_back(job_->registry.Find(name)->create(*p, job_->resources));
      }
      std::unique_ptr<curation::Params> map_params;
      std::string map_stage;
      for (const char* name : {"ikeer_refine", "ik_init"}) {
        for (const curation::StageConfig& s : job_->job.stages) {
          if (s.stage == name && !map_params) {
            map_params = StageParams(*job_, name);
            map_stage = name;
          }
        }
      }
      if (!map_params) map_params = StageParams(*job_, map_stage = "ik_init");
      Check(map_params != nullptr && map_params->Has("keypoint_map"),
            "no stage names a keypoint map");
      map_ = std::make_unique<retarget::KeypointMap>(retarget::KeypointMap::Load(
          retarget::ResolveKeypointMapPath(*map_params, job_->resources, map_stage), *job_->robot));
    } catch (const std::exception& e) {
      job_->problem = e.what();
    }
  }

  ViewHuman Targets(const ViewSample& s) {
    ViewHuman h;
    if (!job_->problem.empty()) {
      h.missing = job_->problem;
      return h;
    }
    try {
      io::CorpusSelection selection;
      selection.ids = {s.id};
      std::vector<io::SequenceRef> refs;
      for (io::SequenceRef& r : corpus_.Select(selection)) {
        if (r.id == s.id) refs.push_back(std::move(r));
      }
      Check(!refs.empty(), "sequence " + s.id + " is not in the corpus " + job_->job.corpus.path);
      curation::Sequence seq;
      seq.ref = refs.front();
      // load on the whole sequence, then (a trimmed piece) the cut, then human_fk: the order
      // of the engine, whose filters cut after load and before the human's FK (so a piece
      // never sees the frames cut away, e.g. NaN frames).
      for (size_t i = 0; i < stages_.size(); ++i) {
        if (i == 1 && (s.frame_offset != 0 || s.frames != seq.frames())) {
          seq = curation::SliceSequence(seq, {s.frame_offset, s.frame_offset + s.frames});
        }
        const curation::StageResult r = stages_[i]->Process(seq);
        Check(
            r.decision == curation::Decision::kKeep,
            std::string(i == 0 ? "load" : "human_fk") + " did not keep " + s.id + ": " + r.details);
      }
      const retarget::HumanKeypoints& human = *seq.human;
      Check(human.num_frames() == s.frames, "the rebuilt human has " +
                                                std::to_string(human.num_frames()) +
                                                " frames, the sample " + std::to_string(s.frames));
      const retarget::HumanScaling scaling = ComputeHumanScaling(*map_, human.skeleton());
      const retarget::FootContacts contacts = retarget::DetectFootContacts(human);
      const retarget::RetargetTargets targets =
          ComputeRetargetTargets(*map_, scaling, human, contacts);
      const int K = map_->num_keypoints();
      for (int k = 0; k < K; ++k) {
        h.names.push_back(map_->keypoint(k).name);
        h.parents.push_back(map_->keypoint(k).parent);
      }
      h.p_W.reserve(static_cast<size_t>(s.frames) * K * 3);
      for (int t = 0; t < s.frames; ++t) {
        for (int k = 0; k < K; ++k) {
          const Eigen::Vector3d& p = targets.position(t, k);
          h.p_W.insert(h.p_W.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())});
        }
      }
    } catch (const std::exception& e) {
      h = ViewHuman();
      h.missing = e.what();
    }
    return h;
  }

 private:
  RunJob* job_;
  io::Beat2Corpus corpus_;
  std::vector<std::unique_ptr<curation::Stage>> stages_;
  std::unique_ptr<retarget::KeypointMap> map_;
};

}  // namespace

curation::view::ViewRun BuildViewRun(const ViewBuildOptions& options) {
  const fs::path& dir = options.run_dir;
  if (!fs::is_regular_file(dir / "run.json")) {
    throw curation::ConfigError({{dir.string(), 0, "", "no run.json (not a run folder)"}});
  }
  const curation::ReportInputs inputs = curation::LoadReportInputs(dir);
  std::unique_ptr<RunJob> job = OpenRunJob(dir, inputs.run);
  const retarget::RobotDescription& robot = *job->robot;
  const retarget::RobotModel& model = robot.model;

  curation::view::ViewRun view;
  view.title = inputs.run.value("job_name", dir.filename().string());
  view.note = job->note;
  std::unique_ptr<filters::CollisionModel> collision;
  if (!robot.collision_path.empty()) {
    collision = std::make_unique<filters::CollisionModel>(
        filters::CollisionModel::Load(robot.collision_path, model));
  }
  if (!options.meshes.empty()) {
    try {
      view.robot = curation::view::RobotFromMeshes(model, options.meshes);
    } catch (const Error& e) {
      throw curation::ConfigError({{options.meshes.string(), 0, "--meshes", e.what()}});
    }
  } else {
    Check(collision != nullptr, robot.yaml_path.string() +
                                    ": the robot has no collision capsules to draw; pass --meshes");
    std::vector<curation::view::BodyCapsule> capsules;
    for (const filters::CollisionCapsule& c : collision->capsules()) {
      capsules.push_back({c.body, c.p_BA, c.p_BB, c.radius});
    }
    view.robot =
        curation::view::RobotFromCapsules(model, capsules, collision->path().filename().string());
  }

  const auto listed = curation::view::ManifestSamples(inputs.manifest);
  std::set<std::string> wanted(options.samples.begin(), options.samples.end());
  for (const std::string& key : options.samples) {
    bool found = false;
    for (const auto& [row, s] : listed)
      found = found || s->value("key", row->value("id", "")) == key;
    if (!found) {
      throw curation::ConfigError(
          {{(dir / "manifest.jsonl").string(), 0, "--sample", "no sample " + key + " in the run"}});
    }
  }
  HumanSource human(job.get());
  for (const auto& [row, s] : listed) {
    ViewSample listing = curation::view::ListedSample(*row, *s);
    if (!wanted.empty() && !wanted.count(listing.key)) {
      view.samples.push_back(std::move(listing));
      continue;
    }
    std::vector<float> depth;
    std::vector<std::string> pair;
    curation::view::FrameHook hook;
    if (collision) {
      hook = [&](int, const retarget::RobotData<double>& data) {
        const filters::SelfContact c = collision->Deepest(data);
        depth.push_back(static_cast<float>(c.depth_m));
        pair.push_back(c.capsule_a < 0 ? ""
                                       : collision->capsule(c.capsule_a).link + " × " +
                                             collision->capsule(c.capsule_b).link);
      };
    }
    ViewSample sample = curation::view::LoadViewSample(dir, *row, *s, robot, view.robot, hook);
    if (collision) {
      sample.series.push_back({"self_collision_depth", "deepest capsule penetration (> 0 overlap)",
                               "m", "collision", std::move(depth), std::move(pair)});
    }
    if (options.human) {
      sample.human = human.Targets(sample);
    } else {
      sample.human.missing = "not requested (--no-human)";
    }
    if (view.initial == 0 && !wanted.empty() && sample.key == options.samples.front()) {
      view.initial = static_cast<int>(view.samples.size());
    }
    view.samples.push_back(std::move(sample));
  }
  return view;
}

}  // namespace ikeer::cli
