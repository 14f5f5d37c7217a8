// Read-only, job-wide resources that stages share: the robot, the human body model, the
// corpus, the job's retarget section, the extension points, where the job lives. Built once by
// OpenJob (curation/open_job.h) before any sequence is processed; outlives every stage.
#pragma once

#include <memory>
#include <string>

#include "curation/core/extensions.h"

namespace ikeer::io {
class Corpus;
}  // namespace ikeer::io

namespace ikeer::retarget {
struct RetargetSetup;
struct RobotDescription;
class SkeletonMap;
class SmplxBodyModel;
}  // namespace ikeer::retarget

namespace ikeer::curation {

struct JobResources {
  // The robot of the job (configs/robots/...); null when a job has no robot (human-only runs).
  std::shared_ptr<const retarget::RobotDescription> robot;
  std::string robot_hash;  // SHA-256 of the robot description files
  // The user's SMPL-X body model, or null for the built-in neutral skeleton.
  std::shared_ptr<const retarget::SmplxBodyModel> body_model;
  // The corpus's skeleton map (`corpus.skeleton_map`: source joint for each SMPL-X joint), for
  // corpora of joint frames (BVH); null for SMPL-X formats.
  std::shared_ptr<const retarget::SkeletonMap> skeleton_map;
  // The rate `load` resamples every sequence to (`corpus.fps`); 0 = keep the file's.
  double target_fps = 0;
  // The job's `retarget:` section (keypoint map, contact rule), loaded once; null when the job
  // has no robot. Every stage that retargets or measures against targets reads this one.
  std::shared_ptr<const retarget::RetargetSetup> retarget;
  // The corpus the job reads (the `load` stage decodes sequences through it); null in unit
  // tests that hand records to stages directly.
  std::shared_ptr<const io::Corpus> corpus;
  // Components' extension points (e.g. ikeer_refine's losses, built-ins and plug-ins'). Null
  // in tests that build stages without a job (stages then fall back to their built-ins).
  std::shared_ptr<const Extensions> extensions;
  std::string config_dir;  // folder of the job file (relative paths in it resolve here)
  std::string output_dir;  // the run's output folder
  std::string cache_dir;   // persistent caches (e.g. reachability maps), shared across runs
};

}  // namespace ikeer::curation
