#include "retarget/stages/ik_init_stage.h"

#include "retarget/keypoint_tasks.h"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "curation/core/products.h"
#include "io/error.h"
#include "retarget/collision_model.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_setup.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"

namespace ikeer::retarget {
namespace {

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
  o.self_collision_weight = p.GetDouble("self_collision_weight");
  o.self_collision_margin_m = p.GetDouble("self_collision_margin_m");
  o.self_collision_activation_m = p.GetDouble("self_collision_activation_m");
  return o;
}

// The robot's capsules when the collision term is on and the robot declares them; null (the term
// off) otherwise.
std::unique_ptr<const CollisionModel> LoadCollision(const RobotDescription& robot,
                                                    const Params& p) {
  if (p.GetDouble("self_collision_weight") <= 0.0 || robot.collision_path.empty()) return nullptr;
  return std::make_unique<const CollisionModel>(
      CollisionModel::Load(robot.collision_path, robot.model));
}

IkOptions OptionsFor(const Params& p, const CollisionModel* collision) {
  IkOptions o = OptionsFromParams(p);
  if (collision == nullptr) o.self_collision_weight = 0.0;
  return o;
}

class IkInitStage : public curation::Stage {
 public:
  IkInitStage(const Params& p, const curation::JobResources& r)
      : robot_(RequireRobot(r)),
        setup_(r.retarget),
        collision_(LoadCollision(*robot_, p)),
        solver_(robot_->model,
                IkTasksFromMap(setup_->map, kStageName, p.GetDouble("position_weight_scale"),
                               p.GetDouble("rotation_weight_scale")),
                OptionsFor(p, collision_.get()), collision_.get()),
        q_start_(Eigen::VectorXd::Zero(robot_->model.num_q())) {}

  StageResult Process(Sequence& seq) override {
    if (!seq.retarget) {
      return StageResult::Fail("no_targets",
                               "ik_init needs the retarget inputs (retarget_targets stage)");
    }
    const RetargetTargets& targets = seq.retarget->targets;
    if (targets.frames() == 0) return StageResult::Fail("no_frames", "the motion has no frames");
    IkSequence run = SolveIkSequence(&solver_, targets, 0, targets.frames(), q_start_);

    seq.robot = std::move(run.trajectory);
    seq.robot.contacts = seq.retarget->contacts.contacts;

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
    // 1 when the links were kept apart (a robot without capsules has no collision term).
    m["self_collision_term"] = solver_.has_collision() ? 1 : 0;
    if (!run.min_pair_distance_m.empty()) {
      const double d_min =
          *std::min_element(run.min_pair_distance_m.begin(), run.min_pair_distance_m.end());
      m["self_collision_depth_max_m"] = std::max(0.0, -d_min);
    }
    return StageResult::Keep(std::move(m));
  }

 private:
  static std::shared_ptr<const RobotDescription> RequireRobot(const curation::JobResources& r) {
    if (!r.robot || !r.retarget) {
      throw Error("ik_init: the job has no robot (set `robot:` in the job file)");
    }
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

  std::shared_ptr<const RobotDescription> robot_;    // keeps the model alive for solver_
  std::shared_ptr<const RetargetSetup> setup_;       // and the map
  std::unique_ptr<const CollisionModel> collision_;  // null: no collision term
  IkSolver solver_;
  Eigen::VectorXd q_start_;
};

}  // namespace

curation::StageInfo IkInitStageInfo() {
  curation::ParamDecls d;
  d.Int("max_iterations", 10, 1, 1000, "Ceres iterations per warm-started frame")
      .Int("cold_start_iterations", 60, 1, 10000, "Ceres iterations for the first frame")
      .Double("regularization", 1e-3, 0.0, 1e6,
              "weight of ||q - q_previous||^2 (rad^2) pulling each frame toward the last")
      .Double("position_weight_scale", 1.0, 0.0, 1e6, "multiplies every ik_init position weight")
      .Double("rotation_weight_scale", 1.0, 0.0, 1e6, "multiplies every ik_init rotation weight")
      .String("linear_solver", "dense_normal_cholesky", "Ceres linear solver",
              {"dense_normal_cholesky", "dense_qr"})
      .Double("self_collision_weight", 1e4, 0.0, 1e9,
              "weight of the hinge max(0, margin - capsule distance)^2 (per m^2) keeping the "
              "links apart, on the capsules of robot.yaml's `collision` file (a robot without "
              "one has no such term; 0 = off): a hand the human holds at its thigh ends beside "
              "the robot's hip, not in it")
      .Double("self_collision_margin_m", 0.02, 0.0, 0.5,
              "the capsule surfaces are held this far apart (m); twice the refinement's "
              "margin, so the refinement starts with room to smooth the path a hand takes "
              "around a hip")
      .Double("self_collision_activation_m", 0.1, 0.0, 1.0,
              "pairs nearer than margin + this at the frame's start (the previous frame's "
              "pose) get a row (m); a hand moves up to ~0.1 m per frame in a fast swing")
      .Moved("keypoint_map", "moved to the job's `retarget.keypoint_map`")
      .Moved("contact_max_step_m", "moved to the job's `retarget.contact_max_step_m`")
      .Moved("contact_height_band_m", "moved to the job's `retarget.contact_height_band_m`");
  curation::StageInfo info{
      kStageName,
      "sparse-keypoint IK initialisation: scaled human keypoints -> robot joints per frame",
      std::move(d),
      [](const Params& p, const curation::JobResources& r) {
        return std::make_unique<IkInitStage>(p, r);
      },
      {"retarget_targets"}};
  info.needs_products = {curation::kProductRetarget};
  info.makes_products = {curation::kProductTrajectory};
  return info;
}

}  // namespace ikeer::retarget
