// How the refinement cuts one frame's parameters x_t = [p_WR (3), q (num_q)] into Ceres
// parameter blocks, and the adapter that lets a cost written against whole frames run on them.
//
// Why: Ceres treats every Jacobian block as dense. With one 32-wide block per frame, a loss
// that touches one joint at a time (limits, velocities, accelerations) hands Ceres a 32 x 32
// block that is all zeros but its diagonal, and the normal equations J^T J, the column scaling
// and every matrix-vector product pay for the zeros (it was 80 % of the refinement's time).
// Cut along the kinematic tree instead — the root translation, then one span per limb chain
// (G1: two legs, the waist, two arms) — those losses get span-sized blocks, and a loss on body
// points (feet, wrists) touches only the spans that move them.
//
//   FrameLayout layout = FrameLayout::FromModel(model);      // spans cover [0, block_size)
//   layout.SpansMovingBodies({left_foot_body})               // mask: root + left leg
//   ceres::CostFunction* c = new FrameBlockCost(frame_cost, 2, layout, mask);  // owns frame_cost
#pragma once

#include <ceres/ceres.h>

#include <memory>
#include <vector>

#include "retarget/robot_model.h"

namespace ikeer::retarget {

// Coordinates [offset, offset + size) of x_t.
struct FrameSpan {
  int offset = 0;
  int size = 0;
};

class FrameLayout {
 public:
  // Span 0 is the root translation [0, 3); then the joints grouped into chains: a joint starts a
  // chain when its parent body is the root or branches (has several movable children); otherwise it
  // continues its parent's chain. A chain that is not contiguous in q order becomes several spans.
  static FrameLayout FromModel(const RobotModel& model);

  int block_size() const { return block_size_; }
  int num_spans() const { return static_cast<int>(spans_.size()); }
  const FrameSpan& span(int s) const { return spans_[static_cast<size_t>(s)]; }
  // Span holding coordinate c of x_t.
  int SpanOf(int coordinate) const { return span_of_[static_cast<size_t>(coordinate)]; }
  // Spans whose coordinates move any of `bodies` (the root span always does).
  std::vector<bool> SpansMovingBodies(const RobotModel& model,
                                      const std::vector<int>& bodies) const;
  std::vector<bool> AllSpans() const { return std::vector<bool>(spans_.size(), true); }

 private:
  int block_size_ = 0;
  std::vector<FrameSpan> spans_;
  std::vector<int> span_of_;
};

// A cost over k whole frames (parameter blocks of block_size each, as the loss API's
// LossContext::Add gives them), presented to Ceres as the selected spans of each frame. The
// frame cost's Jacobian columns outside the selected spans must be zero (they are dropped).
class FrameBlockCost final : public ceres::CostFunction {
 public:
  // Takes ownership of `frame_cost`. `spans_used` has one flag per span of `layout`.
  FrameBlockCost(ceres::CostFunction* frame_cost, const FrameLayout& layout,
                 std::vector<bool> spans_used);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The spans used, in order (blocks of frame f are f * used_spans().size() + s).
  const std::vector<int>& used_spans() const { return used_; }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  const FrameLayout& layout_;  // owned by the solver, outlives the problem
  std::vector<int> used_;
  int frames_ = 0;
};

}  // namespace ikeer::retarget
