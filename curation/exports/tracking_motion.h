// The motion file mjlab's tracking task (BeyondMimic's method on MuJoCo) reads, computed from
// ikeer's own kinematics instead of replaying a CSV in a simulator (its `csv_to_npz`). The keys
// are BeyondMimic's; its Isaac Lab trainer (whole_body_tracking) indexes bodies and joints in
// Isaac Lab's breadth-first order instead, so it should convert the CSV export itself.
//
// Layout (np.load(f) without pickle; N frames at `fps`, B bodies, n joints, all in the
// simulator's model order, see model_order.h; world frame W, metres, radians, seconds):
//   fps             (1,)      float64  the output rate (output.tracking_fps, default 50)
//   joint_pos       (N, n)    float32  joint angles
//   joint_vel       (N, n)    float32  their rates: np.gradient(joint_pos, 1 / fps, axis=0)
//   body_pos_w      (N, B, 3) float32  body (link frame) origins p_WB
//   body_quat_w     (N, B, 4) float32  orientations R_WB as (w, x, y, z), w >= 0
//   body_lin_vel_w  (N, B, 3) float32  v_WB, velocity of the body origin, in W
//   body_ang_vel_w  (N, B, 3) float32  w_WB, angular velocity, in W
//   joint_names     (n,)      <U       the joints, in column order (extra: readers ignore it)
//   body_names      (B,)      <U       the bodies, in axis order; body 0 is the root
//
// Resampling follows csv_to_npz exactly: duration = (T - 1) / fps_in, output times
// t_i = i / fps_out for i < N = len(arange(0, duration, 1 / fps_out)) (the end frame is not
// reached), source position x = t_i / duration · (T - 1), i0 = floor(x), i1 = min(i0 + 1, T - 1),
// blend = x - i0; root position and joints are lerped, the root orientation slerped (shortest
// arc). Root linear velocity and joint velocities are np.gradient of the resampled values
// (central differences, one-sided at the ends); the root angular velocity is
// log(R_{i+1} R_{i-1}ᵀ) / (2 dt), repeated at the ends (their `_so3_derivative`). Every body's
// velocity is then the Jacobian times the generalised velocity, the root's twist included:
//   v_WB = v_WR + w_WR × (p_WB − p_WR) + J_v(q) q̇,   w_WB = w_WR + J_w(q) q̇,
// which is what the simulator reports for body_link_lin_vel_w / body_link_ang_vel_w after it is
// given those root and joint velocities. A 1-frame sample gives 1 frame with zero velocities
// (csv_to_npz cannot take one); 2 output frames use one-sided differences throughout.
#pragma once

#include <string>
#include <vector>

#include "curation/exports/model_order.h"

namespace ikeer::retarget {
struct RobotDescription;
struct RobotTrajectory;
}  // namespace ikeer::retarget

namespace ikeer::curation {

// csv_to_npz's number of output frames for `frames` input frames: len(np.arange(0, (frames - 1)
// / fps_in, 1 / fps_out)) computed with the same double arithmetic; 1 for a single frame.
int TrackingFrameCount(int frames, double fps_in, double fps_out);

struct TrackingMotion {
  double fps = 50.0;
  int frames = 0;  // N
  std::vector<std::string> joint_names;
  std::vector<std::string> body_names;
  std::vector<float> joint_pos, joint_vel;                        // (N, n), row-major
  std::vector<float> body_pos_w, body_lin_vel_w, body_ang_vel_w;  // (N, B, 3)
  std::vector<float> body_quat_w;                                 // (N, B, 4), wxyz
};

// Frames [begin, end) of `robot` (at robot.fps), resampled to fps_out.
TrackingMotion ComputeTrackingMotion(const retarget::RobotTrajectory& robot, int begin, int end,
                                     const retarget::RobotDescription& description,
                                     const ModelOrder& order, double fps_out);

std::string EncodeTrackingNpz(const TrackingMotion& motion);

}  // namespace ikeer::curation
