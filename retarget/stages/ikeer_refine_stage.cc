#include "retarget/stages/ikeer_refine_stage.h"

#include "curation/core/products.h"
#include "retarget/keypoint_tasks.h"
#include "retarget/retarget_setup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "curation/core/diagnostics.h"
#include "io/error.h"
#include "retarget/ground_contact.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/metrics/upper_body_energy.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/energy_envelope.h"
#include "retarget/stages/refine_solver.h"
#include "retarget/trajectory_fk.h"

namespace ikeer::retarget {
namespace {

using curation::Metrics;
using curation::Params;
using curation::Sequence;
using curation::StageResult;

constexpr char kStageName[] = "ikeer_refine";
// Tuned on the demo corpus (configs/variants): the energy envelope at 0.01 lifts NCC and Align
// over the same objective without it at ~0.1 % more G_MPJPE; at weight 1 it over-fits the
// frame-to-frame jitter of E_a (NCC 0.77 against the human's 0.37), which costs jerk and Align.
constexpr char kDefaultLosses[] = R"([
  {loss: keypoints, weight: 1},
  {loss: energy_envelope, weight: 0.01},
  {loss: joint_limits, weight: 100},
  {loss: joint_velocity, weight: 1},
  {loss: foot_contact, weight: 100},
  {loss: skating, weight: 1},
  {loss: smoothness, weight: 1e-4}
])";

std::shared_ptr<const LossRegistry> BuiltinRegistry() {
  auto r = std::make_shared<LossRegistry>();
  RegisterBuiltinLosses(r.get());
  return r;
}

// One parsed entry of `losses`.
struct LossEntry {
  const LossInfo* info = nullptr;
  std::string name;
  double weight = 1.0;
  Params params;
};

// Parses and checks `losses`; problems go to `d` (with the entry's line).
std::vector<LossEntry> ParseLosses(const Params& p, const std::string& where,
                                   const LossRegistry& registry, curation::Diagnostics* d) {
  std::vector<LossEntry> out;
  const curation::MapList& list = p.GetMapList("losses");
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string key = where + ".losses[" + std::to_string(i) + "]";
    const int line = list[i].line;
    YAML::Node e;
    try {
      e = YAML::Load(list[i].yaml);
    } catch (const YAML::Exception& ex) {
      d->Add(line, key, std::string("not valid YAML: ") + ex.what());
      continue;
    }
    for (const auto& kv : e) {
      const std::string k = kv.first.Scalar();
      if (k != "loss" && k != "weight" && k != "params") {
        d->Add(line, key + "." + k, "unknown key (expected loss, weight, params)");
      }
    }
    if (!e["loss"] || !e["loss"].IsScalar()) {
      d->Add(line, key + ".loss", "required: the name of a registered loss");
      continue;
    }
    LossEntry entry;
    entry.name = e["loss"].Scalar();
    entry.info = registry.Find(entry.name);
    if (entry.info == nullptr) {
      std::string known;
      for (const std::string& n : registry.Names()) known += (known.empty() ? "" : ", ") + n;
      d->Add(line, key + ".loss",
             "unknown loss '" + entry.name + "' (known: " + known + "; plug-ins add more)");
      continue;
    }
    if (e["weight"]) {
      bool ok = e["weight"].IsScalar();
      double w = 0.0;
      if (ok) {
        try {
          size_t pos = 0;
          w = std::stod(e["weight"].Scalar(), &pos);
          ok = pos == e["weight"].Scalar().size() && std::isfinite(w) && w >= 0.0;
        } catch (...) {
          ok = false;
        }
      }
      if (!ok) {
        d->Add(line, key + ".weight", "expected a finite number >= 0");
        continue;
      }
      entry.weight = w;
    }
    curation::Diagnostics sub(d->file());
    entry.params = curation::ResolveParams(entry.info->params, e["params"], key + ".params", &sub);
    for (const curation::Diagnostic& x : sub.items()) d->Add(line, x.key, x.message);
    if (sub.empty()) out.push_back(std::move(entry));
  }
  return out;
}

// The job's loss registry, or null (stages built without a job use the built-ins).
const LossRegistry* JobLosses(const curation::Extensions* extensions) {
  return extensions == nullptr ? nullptr : extensions->Find<LossRegistry>(kLossesExtension);
}

void Validate(const Params& p, const std::string& where, const curation::Extensions* extensions,
              curation::Diagnostics* d) {
  const LossRegistry* losses = JobLosses(extensions);
  std::shared_ptr<const LossRegistry> builtin;
  if (losses == nullptr) {
    builtin = BuiltinRegistry();
    losses = builtin.get();
  }
  ParseLosses(p, where, *losses, d);
  if (p.GetInt("overlap") >= p.GetInt("window")) {
    d->Add(0, where + ".overlap", "must be smaller than window");
  }
}

std::shared_ptr<const RobotDescription> RequireRobot(const curation::JobResources& r) {
  if (!r.robot || !r.retarget) {
    throw Error("ikeer_refine: the job has no robot (set `robot:` in the job file)");
  }
  return r.robot;
}

class IkeerRefineStage : public curation::Stage {
 public:
  IkeerRefineStage(const Params& p, const curation::JobResources& r)
      : robot_(RequireRobot(r)),
        setup_(r.retarget),
        map_(setup_->map),
        solver_(robot_->model,
                IkTasksFromMap(map_, "refine", p.GetDouble("position_weight_scale"),
                               p.GetDouble("rotation_weight_scale")),
                IkOptions{}),
        neutral_(p.GetString("init") == "neutral") {
    std::shared_ptr<const LossRegistry> registry =
        r.extensions ? r.extensions->Share<LossRegistry>(kLossesExtension) : nullptr;
    if (registry == nullptr) registry = BuiltinRegistry();
    curation::Diagnostics d;
    std::vector<LossEntry> entries = ParseLosses(p, kStageName, *registry, &d);
    d.ThrowIfAny();
    for (LossEntry& e : entries) {
      WeightedLoss wl{e.name, e.weight, e.info->create(e.params)};
      wl.loss->Bind(*robot_, map_);
      losses_.push_back(std::move(wl));
    }
    options_.window = static_cast<int>(p.GetInt("window"));
    options_.overlap = static_cast<int>(p.GetInt("overlap"));
    options_.iterations = static_cast<int>(p.GetInt("iterations"));
    options_.outer_iterations = static_cast<int>(p.GetInt("outer_iterations"));
    options_.line_search_steps = static_cast<int>(p.GetInt("line_search_steps"));
    metric_sets_ = &setup_->metrics();
  }

  StageResult Process(Sequence& seq) override {
    if (!seq.retarget) {
      return StageResult::Fail("no_targets",
                               "ikeer_refine needs the retarget inputs (retarget_targets stage)");
    }
    const RetargetTargets& targets = seq.retarget->targets;
    const FootContacts& contacts = seq.retarget->contacts;
    const int T = targets.frames();
    if (T == 0) return StageResult::Fail("no_frames", "the motion has no frames");
    if (!neutral_ && seq.robot.frames() != T) {
      return StageResult::Fail("no_ik_init",
                               "ikeer_refine with init: ik_init needs the ik_init "
                               "stage's trajectory (" +
                                   std::to_string(seq.robot.frames()) + " frames, " + "motion " +
                                   std::to_string(T) + ")");
    }
    RobotTrajectory start = neutral_ ? NeutralStart(targets) : seq.robot;
    if (start.contacts.rows() != T) start.contacts = contacts.contacts;
    // No audio (AMASS, BVH mocap): the energy-envelope loss has nothing to follow and is
    // skipped (it contributes nothing when E_a is empty); the rest of the objective is unchanged.
    const bool audio = seq.has_audio && seq.audio_energy.size() == T;
    const Eigen::VectorXd energy = audio ? seq.audio_energy : Eigen::VectorXd();

    RefineInputs in{robot_.get(),    &map_,   &solver_,     &targets,
                    &start.contacts, &energy, targets.fps()};
    RefineReport report;
    RobotTrajectory out = RefineTrajectory(in, losses_, options_, start, &report);

    Metrics m;
    m["pos_err_mean_m_before"] = MeanPositionError(start, targets);
    m["pos_err_mean_m_after"] = MeanPositionError(out, targets);
    m["ncc_before"] = EnvelopeNcc(start, energy);
    m["limit_violation_rad"] = LimitViolation(out);
    m["windows"] = report.windows;
    m["iterations"] = report.iterations;
    m["usable"] = report.usable ? 1.0 : 0.0;
    for (const auto& [name, c] : report.initial_cost) m["cost_" + name + "_initial"] = c;
    for (const auto& [name, c] : report.final_cost) m["cost_" + name + "_final"] = c;
    seq.robot = std::move(out);
    // On the final trajectory's FK: the sequence's cache, which the stages after this one read.
    m["ncc_after"] =
        UpperBodyEnergyNcc(seq.RobotFk(robot_->model), map_, *metric_sets_, seq.robot, energy);
    StageResult kept = StageResult::Keep(std::move(m));
    if (!audio) {
      kept.metrics["energy_envelope_skipped"] = 1;
      kept.details = "no audio: the energy-envelope loss is skipped";
    }
    return kept;
  }

 private:
  // The zero pose (clamped into the limits) with the root placed on the root keypoint.
  RobotTrajectory NeutralStart(const RetargetTargets& targets) const {
    const int T = targets.frames();
    RobotTrajectory s;
    s.fps = targets.fps();
    s.p_WR.resize(T, 3);
    s.q = Eigen::MatrixXd::Zero(T, robot_->model.num_q());
    const Eigen::VectorXd q0 = solver_.ClampToLimits(Eigen::VectorXd::Zero(robot_->model.num_q()));
    for (int t = 0; t < T; ++t) {
      const Eigen::Matrix3d& R = targets.root_rotation(t);
      s.R_WR.push_back(Eigen::Quaterniond(R).normalized());
      s.p_WR.row(t) = (targets.position(t, 0) - R * map_.keypoint(0).p_BP).transpose();
      s.q.row(t) = q0.transpose();
    }
    return s;
  }

  double MeanPositionError(const RobotTrajectory& traj, const RetargetTargets& targets) {
    double sum = 0.0;
    long n = 0;
    for (int t = 0; t < traj.frames(); ++t) {
      const IkTaskErrors e = solver_.Errors(traj.R_WR[static_cast<size_t>(t)].toRotationMatrix(),
                                            traj.p_WR.row(t).transpose(), traj.q.row(t).transpose(),
                                            targets.positions(t), targets.rotations(t));
      for (size_t k = 0; k < e.position_m.size(); ++k) {
        if (solver_.tasks()[k].position_weight <= 0.0) continue;
        sum += e.position_m[k];
        ++n;
      }
    }
    return n > 0 ? sum / static_cast<double>(n) : 0.0;
  }

  // The metric's E_m (all T frames, one-sided at the ends), as retarget_metrics reports it.
  double EnvelopeNcc(const RobotTrajectory& traj, const Eigen::VectorXd& energy) const {
    return UpperBodyEnergyNcc(robot_->model, map_, *metric_sets_, traj, energy);
  }

  double LimitViolation(const RobotTrajectory& traj) const {
    const Eigen::VectorXd lo = robot_->model.lower_limits(), hi = robot_->model.upper_limits();
    double worst = 0.0;
    for (int t = 0; t < traj.frames(); ++t) {
      for (int j = 0; j < traj.q.cols(); ++j) {
        worst = std::max({worst, traj.q(t, j) - hi[j], lo[j] - traj.q(t, j)});
      }
    }
    return worst;
  }

  std::shared_ptr<const RobotDescription> robot_;
  std::shared_ptr<const RetargetSetup> setup_;  // the job's, shared by every stage
  const KeypointMap& map_;                      // setup_->map
  IkSolver solver_;
  bool neutral_;
  std::vector<WeightedLoss> losses_;
  RefineOptions options_;
  const MetricPointSets* metric_sets_ = nullptr;  // the job's: energy set of ncc_before / ncc_after
};

}  // namespace

curation::StageInfo IkeerRefineStageInfo() {
  curation::ParamDecls d;
  d.MapList("losses", kDefaultLosses,
            "the objective: a list of {loss: <registered loss>, weight: w, params: {...}}")
      .String("init", "ik_init", "start from the ik_init trajectory, or from the zero pose",
              {"ik_init", "neutral"})
      .Int("window", 300, 3, 1000000,
           "frames per Ceres problem (longer sequences: windows); energy_envelope normalises E_m "
           "and E_a per window, so this is also its time scale (600 lowers Align on the demo "
           "corpus)")
      .Int("overlap", 30, 0, 100000, "frames shared by consecutive windows (blended)")
      .Int("iterations", 2, 1, 10000,
           "Ceres iterations per outer iteration (the start is ik_init's optimum; 2 x 2 gives "
           "the demo corpus's NCC and Align of 8 x 2 at a quarter of the time)")
      .Int("outer_iterations", 2, 1, 100,
           "problem rebuilds per window (energy_envelope re-estimates its mean / std)")
      .Int("line_search_steps", 0, 0, 100,
           "Ceres's projected line search steps after each step (0 = off: ~15 % faster, "
           "~0.01 lower NCC on the demo corpus; the joint bounds hold either way)")
      .Moved("keypoint_map", "moved to the job's `retarget.keypoint_map`")
      .Double("position_weight_scale", 1.0, 0.0, 1e6, "multiplies every refine position weight")
      .Double("rotation_weight_scale", 1.0, 0.0, 1e6, "multiplies every refine rotation weight");
  curation::StageInfo info{
      kStageName,
      "IK-EER refinement: windowed Ceres problem over all frames with the configured losses",
      std::move(d),
      [](const Params& p, const curation::JobResources& r) {
        return std::make_unique<IkeerRefineStage>(p, r);
      },
      {"ik_init"}};
  info.validate = Validate;
  info.needs_products = {curation::kProductRetarget};
  info.makes_products = {curation::kProductTrajectory};
  return info;
}

}  // namespace ikeer::retarget
