#include "retarget/stages/frame_blocks.h"

#include <algorithm>
#include <string>

#include "io/error.h"
#include "retarget/robot_kinematics.h"

namespace ikeer::retarget {

FrameLayout FrameLayout::FromModel(const RobotModel& model) {
  const int nq = model.num_q();
  std::vector<int> movable_children(static_cast<size_t>(model.num_bodies()), 0);
  for (const RobotModel::Body& b : model.bodies()) {
    if (b.parent >= 0 && b.q_index >= 0) ++movable_children[static_cast<size_t>(b.parent)];
  }
  // Chain id per joint (q index): the q index of the joint that starts its chain.
  std::vector<int> chain(static_cast<size_t>(nq), -1);
  // Bodies are stored parents first (robot_model.h), so a parent's chain is known first.
  std::vector<int> body_chain(static_cast<size_t>(model.num_bodies()), -1);
  for (int i = 0; i < model.num_bodies(); ++i) {
    const RobotModel::Body& b = model.body(i);
    if (b.parent < 0) continue;
    const int parent = b.parent;
    const RobotModel::Body& pb = model.body(parent);
    if (b.q_index < 0) {
      body_chain[static_cast<size_t>(i)] = body_chain[static_cast<size_t>(parent)];
      continue;
    }
    const bool starts = pb.parent < 0 || pb.q_index < 0 ||
                        movable_children[static_cast<size_t>(parent)] != 1 ||
                        body_chain[static_cast<size_t>(parent)] < 0;
    const int c = starts ? b.q_index : body_chain[static_cast<size_t>(parent)];
    body_chain[static_cast<size_t>(i)] = c;
    chain[static_cast<size_t>(b.q_index)] = c;
  }
  FrameLayout l;
  l.block_size_ = kRootColumns + nq;
  l.spans_.push_back({0, kRootColumns});
  for (int j = 0; j < nq; ++j) {
    const bool extend = j > 0 && chain[static_cast<size_t>(j)] == chain[static_cast<size_t>(j - 1)];
    if (extend) {
      ++l.spans_.back().size;
    } else {
      l.spans_.push_back({kRootColumns + j, 1});
    }
  }
  for (int s = 0; s < l.num_spans(); ++s) {
    for (int k = 0; k < l.spans_[static_cast<size_t>(s)].size; ++k) l.span_of_.push_back(s);
  }
  return l;
}

std::vector<bool> FrameLayout::SpansMovingBodies(const RobotModel& model,
                                                 const std::vector<int>& bodies) const {
  std::vector<bool> used(spans_.size(), false);
  used[0] = true;  // the root translation moves everything
  for (int b : bodies) {
    for (int i = b; i >= 0; i = model.body(i).parent) {
      const int q = model.body(i).q_index;
      if (q >= 0) used[static_cast<size_t>(SpanOf(kRootColumns + q))] = true;
    }
  }
  return used;
}

FrameBlockCost::FrameBlockCost(ceres::CostFunction* frame_cost, const FrameLayout& layout,
                               std::vector<bool> spans_used)
    : inner_(frame_cost), layout_(layout) {
  if (static_cast<int>(spans_used.size()) != layout.num_spans()) {
    throw Error("FrameBlockCost: " + std::to_string(spans_used.size()) + " span flags for " +
                std::to_string(layout.num_spans()) + " spans");
  }
  for (int s = 0; s < layout.num_spans(); ++s) {
    if (spans_used[static_cast<size_t>(s)]) used_.push_back(s);
  }
  for (int size : inner_->parameter_block_sizes()) {
    if (size != layout.block_size()) {
      throw Error("FrameBlockCost: a frame cost's parameter block has " + std::to_string(size) +
                  " coordinates, a frame " + std::to_string(layout.block_size()));
    }
  }
  frames_ = static_cast<int>(inner_->parameter_block_sizes().size());
  set_num_residuals(inner_->num_residuals());
  for (int f = 0; f < frames_; ++f) {
    for (int s : used_) mutable_parameter_block_sizes()->push_back(layout.span(s).size);
  }
}

namespace {

// Gather / scatter space, per thread rather than per cost: a window has thousands of costs and
// evaluates them one at a time (Ceres runs single-threaded per worker), so one buffer serves
// them all and building the problem allocates nothing here.
struct Scratch {
  std::vector<double> x;    // frames x block_size, gathered
  std::vector<double> jac;  // frames x (residuals x block_size), row-major per frame
  std::vector<const double*> x_ptrs;
  std::vector<double*> jac_ptrs;
};

Scratch& ThreadScratch() {
  static thread_local Scratch scratch;
  return scratch;
}

}  // namespace

bool FrameBlockCost::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const int n = layout_.block_size();
  const int m = num_residuals();
  const size_t per_frame = used_.size();
  Scratch& sc = ThreadScratch();
  const size_t frames = static_cast<size_t>(frames_);
  if (sc.x.size() < frames * static_cast<size_t>(n)) sc.x.resize(frames * static_cast<size_t>(n));
  if (sc.jac.size() < frames * static_cast<size_t>(n * m)) {
    sc.jac.resize(frames * static_cast<size_t>(n * m));
  }
  sc.x_ptrs.resize(frames);
  sc.jac_ptrs.resize(frames);
  bool any_jac = false;
  for (int f = 0; f < frames_; ++f) {
    double* xf = &sc.x[static_cast<size_t>(f * n)];
    // Spans the cost does not use are left as they are: it does not depend on them.
    bool want = false;
    for (size_t k = 0; k < per_frame; ++k) {
      const FrameSpan& sp = layout_.span(used_[k]);
      std::copy_n(parameters[static_cast<size_t>(f) * per_frame + k], sp.size, xf + sp.offset);
      want = want ||
             (jacobians != nullptr && jacobians[static_cast<size_t>(f) * per_frame + k] != nullptr);
    }
    sc.x_ptrs[static_cast<size_t>(f)] = xf;
    sc.jac_ptrs[static_cast<size_t>(f)] =
        want ? &sc.jac[static_cast<size_t>(f) * static_cast<size_t>(n * m)] : nullptr;
    any_jac = any_jac || want;
  }
  if (!inner_->Evaluate(sc.x_ptrs.data(), residuals, any_jac ? sc.jac_ptrs.data() : nullptr)) {
    return false;
  }
  if (!any_jac) return true;
  for (int f = 0; f < frames_; ++f) {
    const double* J = sc.jac_ptrs[static_cast<size_t>(f)];
    if (J == nullptr) continue;
    for (size_t k = 0; k < per_frame; ++k) {
      double* out = jacobians[static_cast<size_t>(f) * per_frame + k];
      if (out == nullptr) continue;
      const FrameSpan& sp = layout_.span(used_[k]);
      for (int r = 0; r < m; ++r) {
        std::copy_n(J + static_cast<size_t>(r * n + sp.offset), sp.size,
                    out + static_cast<size_t>(r * sp.size));
      }
    }
  }
  return true;
}

}  // namespace ikeer::retarget
