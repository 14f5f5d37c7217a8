#include "tools/ikeer/view_builder.h"

#include "retarget/metrics/metric_point_sets.h"

#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "curation/builtins/builtin_stages.h"
#include "curation/core/diagnostics.h"
#include "curation/core/job_resources.h"
#include "curation/core/sequence.h"
#include "curation/html_report.h"
#include "curation/job_config.h"
#include "curation/open_job.h"
#include "curation/run_info.h"
#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_setup.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"

namespace ikeer::cli {
namespace {

namespace fs = std::filesystem;
using curation::view::ViewHuman;
using curation::view::ViewRobot;
using curation::view::ViewSample;
using curation::view::ViewSeries;
using nlohmann::json;

// ---- the run's job ------------------------------------------------------------------------
// The job the run was made with: the job file recorded in run.json, opened by the engine's own
// OpenJob (curation/open_job.h) with the run's corpus and body model (run.json's config), so
// the human is rebuilt by the very stages and `retarget:` set-up of the run.
struct RunJob {
  curation::OpenedJob job;
  std::string problem;  // why the human cannot be rebuilt ("" = it can)
  std::string note;     // shown on the page
};

std::unique_ptr<curation::Params> StageParams(const curation::OpenedJob& job,
                                              const std::string& name) {
  for (const curation::StageConfig& s : job.config.stages) {
    if (s.stage == name) return std::make_unique<curation::Params>(s.params);
  }
  const curation::StageInfo* info = job.stages.Find(name);
  if (info == nullptr) return nullptr;
  return std::make_unique<curation::Params>(curation::DefaultParams(info->params));
}

std::unique_ptr<RunJob> OpenRunJob(const fs::path& run_dir, const curation::RunInfo& run_info) {
  auto r = std::make_unique<RunJob>();
  curation::OpenJobOptions options;
  options.config_file = run_info.job_file;
  options.out_dir = run_dir.string();
  // The run's corpus and body model as run.json records them (a run is often made with
  // --set corpus.path=...), as overrides of the job file (scalars as raw text, lists as YAML).
  const json& config = run_info.config;
  const json& corpus = config.value("corpus", json::object());
  if (corpus.value("path", "") != "") {
    options.overrides.push_back("corpus.path=" + corpus["path"].get<std::string>());
  }
  for (const char* key : {"splits", "speakers", "ids", "exclude_ids"}) {
    const json& v = corpus.value(key, json::array());
    if (v.is_array() && !v.empty()) {
      options.overrides.push_back(std::string("corpus.") + key + "=" + v.dump());
    }
  }
  if (corpus.value("limit", 0) > 0) {
    options.overrides.push_back("corpus.limit=" + std::to_string(corpus["limit"].get<int64_t>()));
  }
  if (config.value("body_model", "") != "") {
    options.overrides.push_back("human.body_model=" + config["body_model"].get<std::string>());
  }
  try {
    r->job = curation::OpenJob(curation::BuiltinRegistries(), options);
  } catch (const curation::ConfigError& e) {
    // The corpus (or body model) may be gone while the shards are still here: draw the robot,
    // say why there is no human.
    r->problem = e.what();
    options.open_corpus = false;
    r->job = curation::OpenJob(curation::BuiltinRegistries(), options);
  }
  if (r->job.config.Hash() != run_info.config_hash) {
    r->note = "the job file " + options.config_file +
              " changed since the run (its config hash differs): the human skeleton is rebuilt "
              "with the job as it is now";
  }
  if (!r->job.resources.robot) {
    throw curation::ConfigError(
        {{options.config_file, 0, "robot", "the job has no robot to draw"}});
  }
  return r;
}

// The scaled human targets of one sample, as the run made them: the job's `load`, `human_fk`
// and `retarget_targets` on the source sequence, with the engine's trimming order — a piece cut
// by a stage before `retarget_targets` (e.g. human_plausibility) has its targets made on that
// piece; otherwise they are the whole sequence's, sliced (retarget/retarget_setup.h).
class HumanSource {
 public:
  explicit HumanSource(RunJob* job) : job_(job) {
    if (!job_->problem.empty()) return;
    try {
      const curation::OpenedJob& j = job_->job;
      for (const char* name : {"load", "human_fk", "retarget_targets"}) {
        const std::unique_ptr<curation::Params> p = StageParams(j, name);
        Check(p != nullptr, std::string("stage ") + name + " is not registered");
        stages_.push_back(j.stages.Find(name)->create(*p, j.resources));
      }
      for (size_t i = 0; i < j.config.stages.size(); ++i) {
        order_[j.config.stages[i].id] = static_cast<int>(i);
        if (j.config.stages[i].stage == "retarget_targets" && targets_index_ < 0) {
          targets_index_ = static_cast<int>(i);
        }
      }
      // A job without retarget_targets: every cut came before the targets are made here.
      if (targets_index_ < 0) targets_index_ = static_cast<int>(j.config.stages.size());
      for (io::SequenceRef& ref : j.SelectSequences()) refs_.emplace(ref.id, std::move(ref));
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
      auto it = refs_.find(s.id);
      Check(it != refs_.end(), "sequence " + s.id + " is not in the job's corpus");
      // The smallest piece made by a cut before retarget_targets that holds the sample.
      std::pair<int, int> early = {0, -1};
      for (const auto& [stage, piece] : s.cut_pieces) {
        if (!BeforeTargets(stage)) continue;
        if (piece.first <= s.frame_offset && s.frame_offset + s.frames <= piece.second &&
            (early.second < 0 || piece.second - piece.first < early.second - early.first)) {
          early = piece;
        }
      }
      curation::Sequence seq;
      seq.ref = it->second;
      for (size_t i = 0; i < stages_.size(); ++i) {
        if (i == 1 && early.second >= 0 && (early.first != 0 || early.second != seq.frames())) {
          seq = curation::SliceSequence(seq, {early.first, early.second});
        }
        const curation::StageResult r = stages_[i]->Process(seq);
        Check(r.decision == curation::Decision::kKeep, std::string(i == 0   ? "load"
                                                                   : i == 1 ? "human_fk"
                                                                            : "retarget_targets") +
                                                           " did not keep " + s.id + ": " +
                                                           r.details);
      }
      Check(seq.retarget.has_value(), "retarget_targets made no targets for " + s.id);
      const int begin = s.frame_offset - seq.frame_offset;
      Check(begin >= 0 && begin + s.frames <= seq.retarget->targets.frames(),
            "the rebuilt targets do not cover the sample's frames");
      const retarget::RetargetTargets& targets = seq.retarget->targets;
      const retarget::KeypointMap& map = job_->job.resources.retarget->map;
      const int K = map.num_keypoints();
      for (int k = 0; k < K; ++k) {
        h.names.push_back(map.keypoint(k).name);
        h.parents.push_back(map.keypoint(k).parent);
      }
      h.p_W.reserve(static_cast<size_t>(s.frames) * K * 3);
      for (int t = begin; t < begin + s.frames; ++t) {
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

  // Whether the cut stage `stage_id` ran before retarget_targets in the job.
  bool BeforeTargets(const std::string& stage_id) const {
    auto it = order_.find(stage_id);
    return it != order_.end() && it->second < targets_index_;
  }

 private:
  RunJob* job_;
  std::vector<std::unique_ptr<curation::Stage>> stages_;
  std::map<std::string, io::SequenceRef> refs_;
  std::map<std::string, int> order_;  // stage id -> position in the job
  int targets_index_ = -1;
};

}  // namespace

curation::view::ViewRun BuildViewRun(const ViewBuildOptions& options) {
  const fs::path& dir = options.run_dir;
  if (!curation::IsRunFolder(curation::RunLayout{dir})) {
    throw curation::ConfigError({{dir.string(), 0, "", "no run.json (not a run folder)"}});
  }
  const curation::ReportInputs inputs = curation::LoadReportInputs(dir);
  std::unique_ptr<RunJob> job = OpenRunJob(dir, inputs.run);
  const retarget::RobotDescription& robot = *job->job.resources.robot;
  const retarget::RobotModel& model = robot.model;

  curation::view::ViewRun view;
  view.title = inputs.run.job_name;
  view.note = job->note;
  std::unique_ptr<retarget::CollisionModel> collision;
  if (!robot.collision_path.empty()) {
    collision = std::make_unique<retarget::CollisionModel>(
        retarget::CollisionModel::Load(robot.collision_path, model));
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
    for (const retarget::CollisionCapsule& c : collision->capsules()) {
      capsules.push_back({c.body, c.p_BA, c.p_BB, c.radius});
    }
    view.robot =
        curation::view::RobotFromCapsules(model, capsules, collision->path().filename().string());
  }

  // E_m from the points the metrics and the energy-envelope loss use (the map's energy set);
  // the markers where the map tracks the human pelvis and wrists.
  {
    const retarget::RetargetSetup& setup = *job->job.resources.retarget;
    const retarget::KeypointMap& map = setup.map;
    for (const int k : setup.metrics().energy) {
      view.robot.energy_points.emplace_back(map.keypoint(k).body, map.keypoint(k).p_BP);
    }
    curation::view::AddKeypointMarkers(model, map, &view.robot);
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
        const retarget::SelfContact c = collision->Deepest(data);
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
