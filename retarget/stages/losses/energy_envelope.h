// The IK-EER energy-envelope loss (method.md) and its alignment score with the audio:
//   E_m(t) = ‖(m_{t+1} − m_{t−1}) / (2Δt)‖₂   (m: the stacked positions of a set of keypoints,
//                                              relative to the pelvis: p_k − p_WR)
//   NCC    = (1/T) Σ_t z_m(t) z_a(t),          z: z-normalisation (mean 0, population std 1)
// evaluated on the interior frames t = 1 .. T−2 (where the central difference exists). z and
// NCC are the metric's (retarget/metrics/energy_ncc.h); only the interior E_m is loss-specific.
//
// The loss `energy_envelope` (L_EE = 1 − NCC) as least squares, linear in T. z-normalisation
// couples all frames through the mean μ and std σ of E_m. We fix (μ, σ) at the current iterate
// for each outer iteration of the refinement (option "b") and minimise the per-frame residuals
//   r_t = (E_m(t) − μ) / σ − z_a(t),
// each touching only frames t−1 and t+1, so the normal equations stay banded (no dense T×T
// block; SPARSE_NORMAL_CHOLESKY factors them in O(T)). At (μ, σ) = the iterate's own mean and
// std, Σ_t r_t² = Σ (z_m − z_a)² = 2T (1 − NCC) exactly (both z have unit mean square), so the
// cost is L_EE up to the constant 2T; the inner minimum E_m = μ + σ z_a has NCC = 1. The
// alternative, (μ, σ) as two free parameters, keeps sparsity (an arrowhead) but its optimum
// over (μ, σ) is T (1 − NCC²) — a different objective that also rewards anti-correlation
// unless σ is bounded — and a consistency residual μ = mean(E_m) would touch every frame
// (a dense row). Re-estimating (μ, σ) between outer iterations costs one FK pass.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "retarget/robot_model.h"
#include "retarget/robot_trajectory.h"
#include "retarget/stages/losses/frame_kinematics.h"

namespace ikeer::retarget {

// m(t): the stacked positions of `points` relative to the pelvis (p_W − p_WR, world axes)
// along `trajectory`, (T, 3 · points). Pelvis-relative so that E_m, and the energy envelope's
// NCC gain, come from gestures: measured in the world frame the root's shake counted as motion
// energy, and the loss bought NCC with it (root jerk 31 m/s³ against 2.5 without the term).
Eigen::MatrixXd PointSignal(const RobotModel& model, const std::vector<BodyPoint>& points,
                            const RobotTrajectory& trajectory);

// E_m on the interior frames only (central differences): T−2 values for frames 1 .. T−2, empty
// when T < 3. This is what the loss's residuals see (each touches x_{t−1}, x_{t+1}); the metric
// (retarget/metrics/energy_ncc.h MotionEnergy) also covers the two end frames with one-sided
// differences, hence the distinct name.
Eigen::VectorXd InteriorMotionEnergy(const Eigen::MatrixXd& signal, double fps);

}  // namespace ikeer::retarget
