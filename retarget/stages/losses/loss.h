// The refinement objective's building block: a loss adds residual blocks over one window of
// frames to the ikeer_refine stage's Ceres problem. Losses are registered by name
// (loss_registry.h) with declared parameters and selected in the job file, each with a weight:
//
//   - stage: ikeer_refine
//     params:
//       losses:
//         - {loss: keypoints, weight: 1}
//         - {loss: energy_envelope, weight: 0.5, params: {keypoints: [left_wrist, right_wrist]}}
//
// The problem (refine_solver.h): per frame the vector x_t = [p_WR (3), q (num_q)] in the
// model's q order (the column order of robot_kinematics.h's Jacobians), q bounded by the URDF
// limits; the root orientation R_WR(t) is fixed (inherited from the human). Ceres sees x_t cut
// into spans (frame_blocks.h: the root translation and one span per limb chain). A loss adds
// costs in one of two ways:
//   - ctx.Add(cost, {ctx.x[i], ...}): the cost's parameter blocks are whole frames (block_size
//     each) — the simple way, and all a plug-in needs; optionally with a span mask
//     (ctx.SpansMoving(bodies)) saying which spans its Jacobian can be non-zero on;
//   - ctx.AddOnSpans(cost, {ctx.Span(i, s), ...}): blocks are single spans, for losses that act
//     coordinate-wise (limits, velocities, accelerations) — much cheaper for Ceres.
// Residual blocks must touch only a few neighbouring frames, so the normal equations stay
// banded and the cost linear in the window length. The solver rebuilds the problem for every outer
// iteration and calls AddResiduals again, so a loss may linearise global quantities (means,
// norms) at the current iterate `ctx.x`.
//
// Writing a loss (also from a plug-in: see curation/core/plugin.h) — a pull of the pelvis
// height toward a constant, one residual per frame, analytic Jacobian:
//
//   class PelvisHeight : public Loss {
//    public:
//     explicit PelvisHeight(const curation::Params& p) : z_(p.GetDouble("z_m")) {}
//     void AddResiduals(const LossContext& ctx, double weight) override {
//       for (int i = 0; i < ctx.frames(); ++i) {
//         ctx.Add(new HeightCost(std::sqrt(weight), z_, ctx.block_size), {ctx.x[i]});
//       }
//     }
//    private:
//     double z_;
//   };
//   registry->Register({"pelvis_height", "keeps the pelvis at z_m",
//                       curation::ParamDecls().Double("z_m", 0.75, 0, 2, "height (m)"),
//                       [](const curation::Params& p) { return std::make_unique<PelvisHeight>(p);
//                       }});
//
// tests/plugins/example_loss_plugin.cc is a complete, built and tested example.
//
// Thread safety: the engine creates one Loss per stage instance (per worker thread) and calls
// it from that thread only; a loss may keep mutable scratch space. Ceres runs single-threaded.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "curation/core/params.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/stages/frame_blocks.h"

namespace ikeer::retarget {

// Everything a loss may read about the window being solved. Pointers are never null unless
// stated; indices i are window frames (0 .. frames()-1), sequence frame = begin + i.
struct LossContext {
  const RobotDescription* robot = nullptr;
  const RobotModel* model = nullptr;
  const KeypointMap* map = nullptr;
  // The keypoint tasks with the map's `refine` weights, and a solver over them whose
  // Evaluate() gives a frame's keypoint residuals and Jacobian (single-threaded use).
  IkSolver* keypoint_solver = nullptr;
  const RetargetTargets* targets = nullptr;       // scaled human keypoint targets, whole sequence
  const Eigen::MatrixXd* contacts = nullptr;      // (T, 2) human foot contacts (left, right)
  const Eigen::VectorXd* audio_energy = nullptr;  // (T) E_a; size 0 when there is no audio
  double fps = 30.0;
  int begin = 0;                      // first sequence frame of the window
  int end = 0;                        // one past the last
  int block_size = 0;                 // 3 + num_q
  std::vector<double*> x;             // per window frame: x_t (block_size, contiguous)
  std::vector<Eigen::Matrix3d> R_WR;  // per window frame: the fixed root orientation
  int outer_iteration = 0;            // 0 on the first build of the problem

  ceres::Problem* problem = nullptr;
  std::vector<ceres::ResidualBlockId>* added = nullptr;  // the current loss's blocks

  const FrameLayout* layout = nullptr;  // how x_t is cut into Ceres blocks

  int frames() const { return end - begin; }
  // Adds a cost over whole frames: `frames` are entries of `x` (the problem takes ownership of
  // `cost`, whose parameter blocks must all have block_size coordinates). `spans`: the spans
  // its Jacobian may be non-zero on (default: all); it is recorded for the loss's cost report.
  void Add(ceres::CostFunction* cost, const std::vector<double*>& frames,
           std::vector<bool> spans = {}) const;
  // Adds a cost whose parameter blocks are spans, each given as Span(i, s).
  void AddOnSpans(ceres::CostFunction* cost, const std::vector<double*>& span_blocks) const;
  // Span s of window frame i (the pointer Ceres knows the block by).
  double* Span(int i, int s) const { return x[static_cast<size_t>(i)] + layout->span(s).offset; }
  // The span mask of a cost on points of `bodies` (model body indices).
  std::vector<bool> SpansMoving(const std::vector<int>& bodies) const {
    return layout->SpansMovingBodies(*model, bodies);
  }
};

class Loss {
 public:
  virtual ~Loss() = default;
  // Adds this loss's residual blocks for the window, scaled so that its cost is
  // weight · (the loss's own cost). Throws Error for inputs it cannot work with.
  virtual void AddResiduals(const LossContext& ctx, double weight) = 0;
  // Called once per stage instance, before any window, to resolve names against the robot
  // and keypoint map. Throws Error naming the parameter at fault.
  virtual void Bind(const RobotDescription& /*robot*/, const KeypointMap& /*map*/) {}
};

using LossFactory = std::function<std::unique_ptr<Loss>(const curation::Params& params)>;

struct LossInfo {
  std::string name;  // registry key, e.g. "energy_envelope"
  std::string doc;   // one line for `ikeer stages`
  curation::ParamDecls params;
  LossFactory create;
};

}  // namespace ikeer::retarget
