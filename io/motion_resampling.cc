#include "io/motion_resampling.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "io/error.h"

namespace ikeer::io {
namespace {

Eigen::Quaterniond FromAxisAngle(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

Eigen::Vector3d ToAxisAngle(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  return aa.angle() * aa.axis();
}

}  // namespace

std::vector<ResampleStep> ResampleGrid(int frames_in, double fps_in, double fps_out) {
  Check(std::isfinite(fps_in) && fps_in > 0,
        "resampling: source frame rate " + std::to_string(fps_in) + " is not positive");
  Check(std::isfinite(fps_out) && fps_out > 0,
        "resampling: target frame rate " + std::to_string(fps_out) + " is not positive");
  std::vector<ResampleStep> grid;
  if (frames_in <= 0) return grid;
  const double ratio = fps_in / fps_out;  // source frames per output frame
  const int64_t frames_out = static_cast<int64_t>(std::floor((frames_in - 1) / ratio + 1e-9)) + 1;
  grid.reserve(static_cast<size_t>(frames_out));
  for (int64_t k = 0; k < frames_out; ++k) {
    const double x = static_cast<double>(k) * ratio;  // position in source frames
    int i0 = static_cast<int>(std::floor(x + 1e-9));
    double alpha = x - i0;
    if (alpha < 1e-9) alpha = 0.0;  // on a source frame (up to rounding of k * ratio)
    if (i0 >= frames_in - 1) {
      i0 = frames_in - 1;
      alpha = 0.0;
    }
    grid.push_back({i0, alpha});
  }
  return grid;
}

SmplxMotion ResampleMotion(const SmplxMotion& motion, double fps_out) {
  if (fps_out == motion.fps) return motion;
  const std::vector<ResampleStep> grid = ResampleGrid(motion.frames(), motion.fps, fps_out);
  SmplxMotion out = motion;
  out.fps = fps_out;
  const int T = static_cast<int>(grid.size());
  const int J = static_cast<int>(motion.poses.cols() / 3);
  out.poses.resize(T, motion.poses.cols());
  out.trans.resize(T, 3);
  for (int k = 0; k < T; ++k) {
    const ResampleStep& s = grid[k];
    const int i1 = s.alpha > 0 ? s.i0 + 1 : s.i0;
    out.trans.row(k) = (1 - s.alpha) * motion.trans.row(s.i0) + s.alpha * motion.trans.row(i1);
    for (int j = 0; j < J; ++j) {
      if (s.alpha == 0) {
        out.poses.block<1, 3>(k, 3 * j) = motion.poses.block<1, 3>(s.i0, 3 * j);
        continue;
      }
      const Eigen::Quaterniond q0 =
          FromAxisAngle(motion.poses.block<1, 3>(s.i0, 3 * j).transpose());
      const Eigen::Quaterniond q1 = FromAxisAngle(motion.poses.block<1, 3>(i1, 3 * j).transpose());
      out.poses.block<1, 3>(k, 3 * j) = ToAxisAngle(q0.slerp(s.alpha, q1)).transpose();
    }
  }
  return out;
}

JointMotion ResampleMotion(const JointMotion& motion, double fps_out) {
  if (fps_out == motion.fps) return motion;
  const std::vector<ResampleStep> grid = ResampleGrid(motion.num_frames, motion.fps, fps_out);
  JointMotion out;
  out.fps = fps_out;
  out.names = motion.names;
  out.parents = motion.parents;
  out.rest_p_WJ = motion.rest_p_WJ;
  out.num_frames = static_cast<int>(grid.size());
  const int J = motion.num_joints();
  out.p_WJ.resize(static_cast<size_t>(out.num_frames) * J);
  out.R_WJ.resize(out.p_WJ.size());
  for (int k = 0; k < out.num_frames; ++k) {
    const ResampleStep& s = grid[k];
    const int i1 = s.alpha > 0 ? s.i0 + 1 : s.i0;
    for (int j = 0; j < J; ++j) {
      const size_t o = static_cast<size_t>(k) * J + j;
      out.p_WJ[o] = (1 - s.alpha) * motion.position(s.i0, j) + s.alpha * motion.position(i1, j);
      if (s.alpha == 0) {
        out.R_WJ[o] = motion.orientation(s.i0, j);
        continue;
      }
      const Eigen::Quaterniond q0(motion.orientation(s.i0, j));
      const Eigen::Quaterniond q1(motion.orientation(i1, j));
      out.R_WJ[o] = q0.slerp(s.alpha, q1).normalized().toRotationMatrix();
    }
  }
  return out;
}

}  // namespace ikeer::io
