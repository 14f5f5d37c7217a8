#include "retarget/stages/refine_solver.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::retarget {

std::vector<std::pair<int, int>> RefineWindows(int frames, int window, int overlap) {
  std::vector<std::pair<int, int>> out;
  if (frames <= 0) return out;
  window = std::max(window, 3);
  overlap = std::clamp(overlap, 0, window - 1);
  if (frames <= window) return {{0, frames}};
  const int step_hint = window - overlap;
  const int n = (frames - overlap + step_hint - 1) / step_hint;  // windows needed
  // Equal lengths L with (n − 1)(L − overlap) + L >= frames.
  const int length = (frames + (n - 1) * overlap + n - 1) / n;
  const int step = length - overlap;
  for (int k = 0; k < n; ++k) {
    const int b = k * step;
    const int e = k + 1 == n ? frames : std::min(frames, b + length);
    out.push_back({b, e});
  }
  return out;
}

namespace {

// Each loss's cost (½ Σ r²) in one evaluation of the problem: the residuals of every loss's
// blocks, in order, summed per loss. (One Evaluate per loss costs a full pass of FK each.)
std::vector<double> LossCosts(ceres::Problem* problem,
                              const std::vector<std::vector<ceres::ResidualBlockId>>& blocks) {
  std::vector<double> cost(blocks.size(), 0.0);
  ceres::Problem::EvaluateOptions eo;
  for (const auto& b : blocks)
    eo.residual_blocks.insert(eo.residual_blocks.end(), b.begin(), b.end());
  if (eo.residual_blocks.empty()) return cost;
  eo.num_threads = 1;
  std::vector<double> r;
  problem->Evaluate(eo, nullptr, &r, nullptr, nullptr);
  size_t at = 0;
  for (size_t l = 0; l < blocks.size(); ++l) {
    for (ceres::ResidualBlockId id : blocks[l]) {
      const int n = problem->GetCostFunctionForResidualBlock(id)->num_residuals();
      for (int k = 0; k < n; ++k, ++at) cost[l] += 0.5 * r[at] * r[at];
    }
  }
  return cost;
}

}  // namespace

RobotTrajectory RefineTrajectory(const RefineInputs& in, std::vector<WeightedLoss>& losses,
                                 const RefineOptions& options, const RobotTrajectory& start,
                                 RefineReport* report) {
  const RobotModel& model = in.robot->model;
  const int T = start.frames();
  const int nq = model.num_q();
  const int bs = kRootColumns + nq;
  if (in.targets->frames() != T || start.p_WR.rows() != T ||
      static_cast<int>(start.R_WR.size()) != T || start.q.cols() != nq) {
    throw Error("RefineTrajectory: the start has " + std::to_string(T) + " frames x " +
                std::to_string(start.q.cols()) + " joints, the targets " +
                std::to_string(in.targets->frames()) + " frames, the robot " + std::to_string(nq) +
                " joints");
  }
  const Eigen::VectorXd lower = model.lower_limits();
  const Eigen::VectorXd upper = model.upper_limits();
  RefineReport local;
  RefineReport& rep = report != nullptr ? *report : local;
  rep = RefineReport{};
  for (const WeightedLoss& l : losses) {
    rep.initial_cost[l.name] = 0.0;
    rep.final_cost[l.name] = 0.0;
  }

  RobotTrajectory out = start;
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < nq; ++j) out.q(t, j) = std::clamp(out.q(t, j), lower[j], upper[j]);
  }
  // Ceres blocks: the root translation and one span per limb chain (frame_blocks.h).
  const FrameLayout layout = FrameLayout::FromModel(model);
  const Eigen::VectorXd empty_energy;
  const Eigen::MatrixXd empty_contacts;
  const auto windows = RefineWindows(T, options.window, options.overlap);
  int previous_end = 0;  // end of the previous window: frames before it are solved
  for (const auto& [b, e] : windows) {
    const int n = e - b;
    std::vector<double> x(static_cast<size_t>(n) * static_cast<size_t>(bs));
    for (int i = 0; i < n; ++i) {
      double* xi = &x[static_cast<size_t>(i * bs)];
      for (int a = 0; a < 3; ++a) xi[a] = out.p_WR(b + i, a);
      for (int j = 0; j < nq; ++j) xi[kRootColumns + j] = out.q(b + i, j);
    }
    LossContext ctx;
    ctx.robot = in.robot;
    ctx.model = &model;
    ctx.map = in.map;
    ctx.keypoint_solver = in.keypoint_solver;
    ctx.targets = in.targets;
    ctx.contacts = in.contacts != nullptr ? in.contacts : &empty_contacts;
    ctx.audio_energy = in.audio_energy != nullptr ? in.audio_energy : &empty_energy;
    ctx.fps = in.fps;
    ctx.begin = b;
    ctx.end = e;
    ctx.block_size = bs;
    ctx.layout = &layout;
    for (int i = 0; i < n; ++i) {
      ctx.x.push_back(&x[static_cast<size_t>(i * bs)]);
      ctx.R_WR.push_back(start.R_WR[static_cast<size_t>(b + i)].toRotationMatrix());
    }
    for (int outer = 0; outer < std::max(1, options.outer_iterations); ++outer) {
      // The losses add well-formed blocks by construction (tested); Ceres's per-block checks
      // would cost a hash lookup per parameter of every residual block of every rebuild.
      ceres::Problem::Options po;
      po.disable_all_safety_checks = true;
      ceres::Problem problem(po);
      for (int i = 0; i < n; ++i) {
        for (int sp = 0; sp < layout.num_spans(); ++sp) {
          const FrameSpan& span = layout.span(sp);
          double* block = ctx.Span(i, sp);
          problem.AddParameterBlock(block, span.size);
          for (int k = 0; k < span.size; ++k) {
            const int j = span.offset + k - kRootColumns;  // joint, or < 0 for the root
            if (j < 0) continue;
            if (std::isfinite(lower[j])) problem.SetParameterLowerBound(block, k, lower[j]);
            if (std::isfinite(upper[j])) problem.SetParameterUpperBound(block, k, upper[j]);
          }
        }
      }
      ctx.problem = &problem;
      ctx.outer_iteration = outer;
      std::vector<std::vector<ceres::ResidualBlockId>> blocks(losses.size());
      for (size_t l = 0; l < losses.size(); ++l) {
        ctx.added = &blocks[l];
        losses[l].loss->AddResiduals(ctx, losses[l].weight);
      }
      if (outer == 0) {
        const std::vector<double> c = LossCosts(&problem, blocks);
        for (size_t l = 0; l < losses.size(); ++l) rep.initial_cost[losses[l].name] += c[l];
      }
      if (problem.NumResidualBlocks() > 0) {
        ceres::Solver::Options so;
        so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
        // Eigen's sparse Cholesky: no OpenMP team (SuiteSparse's spins on the worker's core
        // and costs more than the factorisation on these banded systems).
        so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
        so.max_num_iterations = options.iterations;
        // Bounded problems get a projected line search after each step in Ceres by default;
        // it costs gradient evaluations worth ~15 % of the refinement for +0.01 NCC on the demo
        // corpus. The bounds hold either way (steps are projected onto them).
        so.max_num_line_search_step_size_iterations = options.line_search_steps;
        so.num_threads = 1;
        so.function_tolerance = options.function_tolerance;
        so.gradient_tolerance = options.gradient_tolerance;
        so.parameter_tolerance = options.parameter_tolerance;
        so.logging_type = ceres::SILENT;
        so.minimizer_progress_to_stdout = false;
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        rep.iterations += static_cast<int>(summary.iterations.size()) - 1;
        rep.usable = rep.usable && summary.IsSolutionUsable();
      }
      if (outer + 1 == std::max(1, options.outer_iterations)) {
        const std::vector<double> c = LossCosts(&problem, blocks);
        for (size_t l = 0; l < losses.size(); ++l) rep.final_cost[losses[l].name] += c[l];
      }
    }
    // Stitch: blend the overlap with the previous window linearly, keep the rest.
    const int overlap = std::max(0, previous_end - b);
    for (int i = 0; i < n; ++i) {
      const double* xi = ctx.x[static_cast<size_t>(i)];
      double alpha = 1.0;  // weight of this window's solution
      if (i < overlap) alpha = (i + 1.0) / (overlap + 1.0);
      for (int a = 0; a < 3; ++a) {
        out.p_WR(b + i, a) = (1.0 - alpha) * out.p_WR(b + i, a) + alpha * xi[a];
      }
      for (int j = 0; j < nq; ++j) {
        out.q(b + i, j) = (1.0 - alpha) * out.q(b + i, j) + alpha * xi[kRootColumns + j];
      }
    }
    previous_end = e;
    ++rep.windows;
  }
  return out;
}

}  // namespace ikeer::retarget
