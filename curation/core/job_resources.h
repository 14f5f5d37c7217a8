// Read-only, job-wide resources that stages share: the robot, the human body model, where the
// job lives. Built once by the engine before any sequence is processed; outlives every stage.
#pragma once

#include <memory>
#include <string>

namespace ikeer::retarget {
class LossRegistry;
struct RobotDescription;
class SmplxBodyModel;
}  // namespace ikeer::retarget

namespace ikeer::curation {

struct JobResources {
  // The robot of the job (configs/robots/...); null when a job has no robot (human-only runs).
  std::shared_ptr<const retarget::RobotDescription> robot;
  std::string robot_hash;  // SHA-256 of the robot description files
  // The user's SMPL-X body model, or null for the built-in neutral skeleton.
  std::shared_ptr<const retarget::SmplxBodyModel> body_model;
  // The refinement losses the job may use (built-ins and plug-ins'); null in jobs run
  // without the engine (stages then fall back to the built-ins).
  std::shared_ptr<const retarget::LossRegistry> losses;
  std::string config_dir;  // folder of the job file (relative paths in it resolve here)
  std::string output_dir;  // the run's output folder
  std::string cache_dir;   // persistent caches (e.g. reachability maps), shared across runs
};

}  // namespace ikeer::curation
