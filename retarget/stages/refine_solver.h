// The IK-EER refinement solver: over windows of a sequence, one Ceres problem per window over
// every frame's root position and joints (root orientation fixed), with the objective a list
// of weighted losses (losses/loss.h). Used by the ikeer_refine stage; callable on its own.
//
//   std::vector<WeightedLoss> losses = ...;            // each Bind()-ed to robot and map
//   RefineInputs in{&robot, &map, &keypoint_solver, &targets, &contacts, &audio_energy, fps};
//   RefineReport report;
//   RobotTrajectory out = RefineTrajectory(in, losses, RefineOptions{}, start, &report);
//
// Windows: a sequence longer than `window` frames is cut into windows of equal length that
// overlap by `overlap` frames, solved in order. Each window starts from the previous
// window's result on the overlap (from `start` elsewhere); the overlap is then blended
// linearly from the previous window's solution to the new one, so the stitched trajectory is
// continuous. Joints are hard-bounded by the URDF limits (parameter bounds; the start is
// clamped). Each window is solved `outer_iterations` times, the problem rebuilt in between so
// losses can re-linearise global quantities (energy_envelope's mean / std).
// Deterministic: single-threaded Ceres, SPARSE_NORMAL_CHOLESKY on the banded normal equations,
// fixed iteration counts and tolerances.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "retarget/robot_trajectory.h"
#include "retarget/stages/losses/loss.h"

namespace ikeer::retarget {

struct WeightedLoss {
  std::string name;  // for reports (registry name, or the job's label)
  double weight = 1.0;
  std::unique_ptr<Loss> loss;
};

struct RefineInputs {
  const RobotDescription* robot = nullptr;
  const KeypointMap* map = nullptr;
  IkSolver* keypoint_solver = nullptr;  // tasks with the refine weights
  const RetargetTargets* targets = nullptr;
  const Eigen::MatrixXd* contacts = nullptr;      // (T, 2), or 0 rows
  const Eigen::VectorXd* audio_energy = nullptr;  // (T), or size 0
  double fps = 30.0;
};

struct RefineOptions {
  int window = 300;
  int overlap = 30;
  int iterations = 2;  // Ceres iterations per outer iteration
  int outer_iterations = 2;
  int line_search_steps = 0;  // Ceres's projected line search after each step (0 = off)
  double function_tolerance = 1e-7;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
};

struct RefineReport {
  int windows = 0;
  int iterations = 0;  // Ceres iterations, summed over windows and outer iterations
  // Per loss name: its cost (½ Σ r², weight included) at the start and at the end, summed
  // over windows.
  std::map<std::string, double> initial_cost;
  std::map<std::string, double> final_cost;
  bool usable = true;  // every solve returned a usable point
};

// The windows [begin, end) used for `frames` frames (exposed for tests).
std::vector<std::pair<int, int>> RefineWindows(int frames, int window, int overlap);

// Refines `start` (fps, p_WR, R_WR, q of targets.frames() frames). Throws Error on mismatched
// sizes. The result keeps start's R_WR and contacts.
RobotTrajectory RefineTrajectory(const RefineInputs& inputs, std::vector<WeightedLoss>& losses,
                                 const RefineOptions& options, const RobotTrajectory& start,
                                 RefineReport* report);

}  // namespace ikeer::retarget
