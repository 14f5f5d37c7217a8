#include "curation/open_job.h"

#include <filesystem>

#include "curation/core/diagnostics.h"
#include "curation/core/plugin.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_setup.h"
#include "retarget/robot_description.h"
#include "retarget/skeleton_map.h"
#include "retarget/smplx_body_model.h"

namespace ikeer::curation {
namespace fs = std::filesystem;

std::vector<io::SequenceRef> OpenedJob::SelectSequences() const {
  if (!corpus) return {};
  const CorpusConfig& c = config.corpus;
  return corpus->Select({c.splits, c.speakers, c.ids, c.exclude_ids, c.limit});
}

void LoadJobPlugins(const std::string& config_file, const std::vector<std::string>& overrides,
                    JobRegistries* registries) {
  const std::vector<std::string> plugins = ReadPluginList(config_file, overrides);
  if (plugins.empty()) return;
  PluginContext context;
  context.stages = &registries->stages;
  context.extensions = registries->extensions.get();
  try {
    LoadPlugins(plugins, "", &context);
  } catch (const Error& e) {
    throw ConfigError({{fs::absolute(config_file).string(), 0, "plugins", e.what()}});
  }
}

OpenedJob OpenJob(JobRegistries registries, const OpenJobOptions& options) {
  LoadJobPlugins(options.config_file, options.overrides, &registries);
  OpenedJob job;
  job.config = LoadJobConfig(options.config_file, options.overrides, registries.stages,
                             registries.extensions.get());
  const JobConfig& c = job.config;
  job.stages = std::move(registries.stages);
  job.out_dir = options.out_dir.empty() ? c.output.dir
                                        : fs::absolute(options.out_dir).lexically_normal().string();

  JobResources& r = job.resources;
  r.extensions = registries.extensions;
  r.config_dir = c.base_dir;
  r.output_dir = job.out_dir;
  if (!job.out_dir.empty()) r.cache_dir = (fs::path(job.out_dir) / "cache").string();
  if (!c.robot.empty()) {
    std::shared_ptr<retarget::RobotDescription> robot;
    try {
      robot = std::make_shared<retarget::RobotDescription>(retarget::LoadRobotDescription(c.robot));
      r.robot_hash = retarget::RobotDescriptionHash(*robot);
    } catch (const Error& e) {
      throw ConfigError({{c.file, 0, "robot", e.what()}});
    }
    r.robot = robot;
    auto setup = std::make_shared<retarget::RetargetSetup>();
    setup->keypoint_map_file = c.retarget.keypoint_map;
    setup->contact.max_step_m = c.retarget.contact_max_step_m;
    setup->contact.height_band_m = c.retarget.contact_height_band_m;
    setup->targets.ground_feet = c.retarget.ground_feet;
    setup->targets.pin_feet = c.retarget.pin_feet;
    setup->targets.root_smoothing_s = c.retarget.root_smoothing_s;
    setup->targets.contact_ramp_s = c.retarget.contact_ramp_s;
    try {
      setup->map = retarget::KeypointMap::Load(c.retarget.keypoint_map, *robot);
    } catch (const Error& e) {
      throw ConfigError({{c.file, 0, "retarget.keypoint_map", e.what()}});
    }
    r.retarget = setup;
  }
  if (!c.body_model.empty()) {
    try {
      r.body_model =
          std::make_shared<retarget::SmplxBodyModel>(retarget::SmplxBodyModel::Load(c.body_model));
    } catch (const Error& e) {
      throw ConfigError({{c.file, 0, "human.body_model", e.what()}});
    }
  }
  if (!c.corpus.skeleton_map.empty()) {
    try {
      r.skeleton_map = std::make_shared<retarget::SkeletonMap>(
          retarget::SkeletonMap::Load(c.corpus.skeleton_map));
    } catch (const Error& e) {
      throw ConfigError({{c.file, 0, "corpus.skeleton_map", e.what()}});
    }
  }
  r.target_fps = c.corpus.fps;
  if (options.open_corpus) {
    try {
      io::CorpusOptions corpus_options;
      corpus_options.unit_m = c.corpus.unit_m;
      corpus_options.subject_height_m = c.corpus.subject_height_m;
      corpus_options.up = c.corpus.up;
      corpus_options.forward = c.corpus.forward;
      job.corpus = registries.corpora->Open(c.corpus.format, c.corpus.path, corpus_options);
    } catch (const Error& e) {
      throw ConfigError({{c.file, 0, "corpus.path", e.what()}});
    }
    r.corpus = job.corpus;
  }
  return job;
}

}  // namespace ikeer::curation
