#include "retarget/stages/ik_init_stage.h"
#include "retarget/keypoint_tasks.h"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "io/error.h"
#include "retarget/ground_contact.h"
#include "retarget/human_scaling.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/stages/keypoint_map_path.h"

namespace ikeer::retarget {
namespace {

namespace fs = std::filesystem;
using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;

constexpr char kStageName[] = "ik_init";

IkOptions OptionsFromParams(const Params& p) {
  IkOptions o;
  o.max_iterations = static_cast<int>(p.GetInt("max_iterations"));
  o.cold_start_iterations = static_cast<int>(p.GetInt("cold_start_iterations"));
  o.regularization = p.GetDouble("regularization");
  o.dense_qr = p.GetString("linear_solver") == "dense_qr";
  return o;
}

class IkInitStage : public curation::Stage {
 public:
  IkInitStage(const Params& p, const curation::JobResources& r)
      : robot_(RequireRobot(r)),
        map_(KeypointMap::Load(ResolveKeypointMapPath(p, r, kStageName), *robot_)),
        solver_(robot_->model,
                IkTasksFromMap(map_, kStageName, p.GetDouble("position_weight_scale"),
                               p.GetDouble("rotation_weight_scale")),
                OptionsFromParams(p)),
        q_start_(Eigen::VectorXd::Zero(robot_->model.num_q())) {
    contact_options_.max_step_m = p.GetDouble("contact_max_step_m");
    contact_options_.height_band_m = p.GetDouble("contact_height_band_m");
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.human) {
      return StageResult::Fail("no_human", "ik_init needs the human keypoints (human_fk stage)");
    }
    const HumanKeypoints& human = *seq.human;
    if (human.num_frames() == 0) return StageResult::Fail("no_frames", "the motion has no frames");

    const FootContacts contacts = DetectFootContacts(human, contact_options_);
    const HumanScaling scaling = ComputeHumanScaling(map_, human.skeleton());
    const RetargetTargets targets = ComputeRetargetTargets(map_, scaling, human, contacts);
    IkSequence run = SolveIkSequence(&solver_, targets, 0, targets.frames(), q_start_);

    seq.robot = std::move(run.trajectory);
    seq.robot.contacts = contacts.contacts;

    Metrics m;
    AddErrorMetrics(run, &m);
    double it_sum = 0.0;
    int it_max = 0;
    for (int it : run.iterations) {
      it_sum += it;
      it_max = std::max(it_max, it);
    }
    m["iterations_mean"] = it_sum / static_cast<double>(run.iterations.size());
    m["iterations_max"] = it_max;
    m["unusable_frames"] = run.unusable_frames;
    m["ground_z_m"] = contacts.ground_z;
    m["ground_shift_m"] = targets.ground_shift_z;
    m["ground_from_contacts"] =
        (targets.ground_from_contacts && contacts.levels_from_contacts) ? 1.0 : 0.0;
    m["contact_frac_left"] = contacts.contacts.col(0).mean();
    m["contact_frac_right"] = contacts.contacts.col(1).mean();
    m["scale_root"] = scaling.root_scale;
    for (const ChainScale& c : scaling.chains) m["scale_" + c.name] = c.scale;
    return StageResult::Keep(std::move(m));
  }

 private:
  static std::shared_ptr<const RobotDescription> RequireRobot(const curation::JobResources& r) {
    if (!r.robot) throw Error("ik_init: the job has no robot (set `robot:` in the job file)");
    return r.robot;
  }

  void AddErrorMetrics(const IkSequence& run, Metrics* m) const {
    double p_sum = 0.0, p_max = 0.0, r_sum = 0.0, r_max = 0.0;
    long p_n = 0, r_n = 0;
    const std::vector<IkTask>& tasks = solver_.tasks();
    for (int t = 0; t < run.position_error.rows(); ++t) {
      for (size_t k = 0; k < tasks.size(); ++k) {
        const int kk = static_cast<int>(k);
        if (tasks[k].position_weight > 0.0) {
          p_sum += run.position_error(t, kk);
          p_max = std::max(p_max, run.position_error(t, kk));
          ++p_n;
        }
        if (tasks[k].rotation_weight > 0.0) {
          r_sum += run.rotation_error(t, kk);
          r_max = std::max(r_max, run.rotation_error(t, kk));
          ++r_n;
        }
      }
    }
    (*m)["pos_err_mean_m"] = p_n > 0 ? p_sum / static_cast<double>(p_n) : 0.0;
    (*m)["pos_err_max_m"] = p_max;
    (*m)["rot_err_mean_rad"] = r_n > 0 ? r_sum / static_cast<double>(r_n) : 0.0;
    (*m)["rot_err_max_rad"] = r_max;
  }

  std::shared_ptr<const RobotDescription> robot_;  // keeps the model alive for solver_
  KeypointMap map_;
  IkSolver solver_;
  FootContactOptions contact_options_;
  Eigen::VectorXd q_start_;
};

}  // namespace

curation::StageInfo IkInitStageInfo() {
  curation::ParamDecls d;
  d.String("keypoint_map", kDefaultKeypointMap,
           "keypoint map YAML, relative to the job's config folder (default: the shipped G1 map)")
      .Int("max_iterations", 10, 1, 1000, "Ceres iterations per warm-started frame")
      .Int("cold_start_iterations", 60, 1, 10000, "Ceres iterations for the first frame")
      .Double("regularization", 1e-3, 0.0, 1e6,
              "weight of ||q - q_previous||^2 (rad^2) pulling each frame toward the last")
      .Double("position_weight_scale", 1.0, 0.0, 1e6, "multiplies every ik_init position weight")
      .Double("rotation_weight_scale", 1.0, 0.0, 1e6, "multiplies every ik_init rotation weight")
      .String("linear_solver", "dense_normal_cholesky", "Ceres linear solver",
              {"dense_normal_cholesky", "dense_qr"})
      .Double("contact_max_step_m", 0.01, 0.0, 1.0,
              "foot contact: largest ankle/foot joint step per frame at 30 fps (scaled by fps)")
      .Double("contact_height_band_m", 0.025, 0.0, 1.0,
              "foot contact: largest distance of the joint from its ground level (m)");
  return {kStageName,
          "sparse-keypoint IK initialisation: scaled human keypoints -> robot joints per frame",
          std::move(d),
          [](const Params& p, const curation::JobResources& r) {
            return std::make_unique<IkInitStage>(p, r);
          },
          {"human_fk"}};
}

}  // namespace ikeer::retarget
