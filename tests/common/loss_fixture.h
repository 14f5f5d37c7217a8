// The refinement losses' test fixture, shared by tests/retarget/losses_test.cc (residuals and
// Jacobians) and loss_refinement_test.cc (solves with them): the G1 with its keypoint map and
// random targets over a short window, the Jacobian check against central differences, and the
// refinement's outer-iteration solve.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/test_util.h"
#include "curation/core/params.h"
#include "retarget/ik_solver.h"
#include "retarget/keypoint_map.h"
#include "retarget/keypoint_tasks.h"
#include "retarget/retarget_targets.h"
#include "retarget/robot_description.h"
#include "retarget/stages/frame_blocks.h"
#include "retarget/stages/losses/builtin_losses.h"
#include "retarget/stages/losses/loss.h"

namespace ikeer::retarget::loss_testing {

// A window of T frames of random poses (some joints past the soft limit margin) and random
// keypoint targets, contacts and audio energy, for residuals that are far from zero.
struct Fixture {
  RobotDescription robot;
  KeypointMap map;
  FrameLayout layout;
  std::unique_ptr<IkSolver> solver;
  RetargetTargets targets;
  Eigen::MatrixXd contacts;
  Eigen::VectorXd energy;
  std::vector<double> x;
  std::vector<Eigen::Matrix3d> R;
  int T = 8;

  Fixture()
      : robot(LoadRobotDescription(testing::SourceDir() /
                                   "configs/robots/unitree_g1_29dof/robot.yaml")),
        map(KeypointMap::Load(testing::SourceDir() / "configs/keypoint_maps/g1_smplx.yaml", robot)),
        layout(FrameLayout::FromModel(robot.model)) {
    solver = std::make_unique<IkSolver>(robot.model, IkTasksFromMap(map, "refine"), IkOptions{});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int K = map.num_keypoints();
    targets = RetargetTargets(30.0, T, K);
    const int nq = robot.model.num_q();
    const Eigen::VectorXd lo = robot.model.lower_limits(), hi = robot.model.upper_limits();
    x.resize(static_cast<size_t>(T * (3 + nq)));
    for (int t = 0; t < T; ++t) {
      for (int k = 0; k < K; ++k) {
        targets.mutable_position(t, k) = Eigen::Vector3d(u(rng), u(rng), 0.5 + u(rng));
        targets.mutable_rotation(t, k) =
            Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized())
                .toRotationMatrix();
      }
      R.push_back(Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix());
      double* xt = &x[static_cast<size_t>(t * (3 + nq))];
      for (int a = 0; a < 3; ++a) xt[a] = 0.1 * u(rng) + (a == 2 ? 0.05 : 0.0);
      for (int j = 0; j < nq; ++j) {
        // Mostly inside, some joints beyond the soft margin so the hinges are active.
        xt[3 + j] = lo[j] + (hi[j] - lo[j]) * (j % 5 == 0 ? 0.995 : 0.5 + 0.4 * u(rng));
      }
    }
    contacts = Eigen::MatrixXd::Ones(T, 2);
    contacts(3, 1) = 0.0;
    energy.resize(T);
    for (int t = 0; t < T; ++t) energy(t) = u(rng);
  }

  LossContext Context(ceres::Problem* problem, std::vector<ceres::ResidualBlockId>* added) {
    LossContext c;
    c.robot = &robot;
    c.model = &robot.model;
    c.map = &map;
    c.keypoint_solver = solver.get();
    c.targets = &targets;
    c.contacts = &contacts;
    c.audio_energy = &energy;
    c.fps = 30.0;
    c.begin = 0;
    c.end = T;
    c.block_size = 3 + robot.model.num_q();
    c.layout = &layout;
    for (int t = 0; t < T; ++t) {
      c.x.push_back(&x[static_cast<size_t>(t * c.block_size)]);
      c.R_WR.push_back(R[static_cast<size_t>(t)]);
    }
    c.problem = problem;
    c.added = added;
    return c;
  }
};

// Max |analytic − numeric| over every residual block's Jacobian, relative to its scale.
inline double WorstJacobianError(ceres::Problem* problem,
                                 const std::vector<ceres::ResidualBlockId>& blocks, int* checked) {
  double worst = 0.0;
  for (ceres::ResidualBlockId id : blocks) {
    const ceres::CostFunction* cost = problem->GetCostFunctionForResidualBlock(id);
    std::vector<double*> params;
    problem->GetParameterBlocksForResidualBlock(id, &params);
    const int nr = cost->num_residuals();
    const auto& sizes = cost->parameter_block_sizes();
    std::vector<std::vector<double>> J(sizes.size());
    std::vector<double*> Jp;
    for (size_t b = 0; b < sizes.size(); ++b) {
      J[b].assign(static_cast<size_t>(nr * sizes[b]), 0.0);
      Jp.push_back(J[b].data());
    }
    std::vector<double> r(static_cast<size_t>(nr)), rp(r), rm(r);
    if (!cost->Evaluate(params.data(), r.data(), Jp.data())) return 1e9;
    for (size_t b = 0; b < sizes.size(); ++b) {
      for (int c = 0; c < sizes[b]; ++c) {
        const double h = 1e-6;
        const double keep = params[b][c];
        params[b][c] = keep + h;
        cost->Evaluate(params.data(), rp.data(), nullptr);
        params[b][c] = keep - h;
        cost->Evaluate(params.data(), rm.data(), nullptr);
        params[b][c] = keep;
        for (int i = 0; i < nr; ++i) {
          const double numeric =
              (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2 * h);
          const double analytic = J[b][static_cast<size_t>(i * sizes[b] + c)];
          worst = std::max(worst, std::abs(numeric - analytic) / (1.0 + std::abs(numeric)));
        }
      }
    }
    ++*checked;
  }
  return worst;
}

// Built-in losses with their default parameters and a weight each, bound to the fixture's robot.
using WeightedLosses = std::vector<std::pair<std::unique_ptr<Loss>, double>>;
inline WeightedLosses BoundBuiltinLosses(const Fixture& f,
                                         const std::vector<std::pair<std::string, double>>& named) {
  LossRegistry registry;
  RegisterBuiltinLosses(&registry);
  WeightedLosses losses;
  for (const auto& [name, weight] : named) {
    const LossInfo* info = registry.Find(name);
    losses.emplace_back(info->create(curation::DefaultParams(info->params)), weight);
    losses.back().first->Bind(f.robot, f.map);
  }
  return losses;
}

// Outer iterations as the refinement runs them: the problem rebuilt at each iterate (4 of them,
// 30 dense-QR steps each), from f->x in place. `joint_bounds`: each frame one whole parameter
// block (no frame layout), its joints bounded by the model's limits.
inline void SolveOuterIterations(Fixture* f, WeightedLosses* losses, bool joint_bounds) {
  const RobotModel& model = f->robot.model;
  const int n = 3 + model.num_q();
  for (int outer = 0; outer < 4; ++outer) {
    ceres::Problem problem;
    std::vector<ceres::ResidualBlockId> added;
    LossContext ctx = f->Context(&problem, &added);
    if (joint_bounds) ctx.layout = nullptr;
    ctx.outer_iteration = outer;
    for (auto& [loss, weight] : *losses) loss->AddResiduals(ctx, weight);
    if (joint_bounds) {
      for (int t = 0; t < f->T; ++t) {
        double* xt = f->x.data() + static_cast<size_t>(t * n);
        for (int j = 0; j < model.num_q(); ++j) {
          problem.SetParameterLowerBound(xt, 3 + j, model.joint(j).lower);
          problem.SetParameterUpperBound(xt, 3 + j, model.joint(j).upper);
        }
      }
    }
    ceres::Solver::Options o;
    o.max_num_iterations = 30;
    o.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    ceres::Solve(o, &problem, &summary);
  }
}

}  // namespace ikeer::retarget::loss_testing
