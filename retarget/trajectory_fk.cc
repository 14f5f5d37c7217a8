#include "retarget/trajectory_fk.h"

#include <string>

#include "io/error.h"
#include "retarget/trajectory_kinematics.h"

namespace ikeer::retarget {

TrajectoryFk::TrajectoryFk(const RobotModel& model, const RobotTrajectory& traj)
    : model_(&model), p_WR_(traj.p_WR), q_(traj.q), R_WR_(traj.R_WR) {
  const int T = traj.frames();
  if (traj.p_WR.rows() != T || traj.p_WR.cols() != 3 || static_cast<int>(traj.R_WR.size()) != T ||
      traj.q.cols() != model.num_q()) {
    throw Error("trajectory FK: the trajectory has " + std::to_string(T) + " x " +
                std::to_string(traj.q.cols()) + " joint values (robot '" + model.source() +
                "': " + std::to_string(model.num_q()) + "), " + std::to_string(traj.p_WR.rows()) +
                " root positions and " + std::to_string(traj.R_WR.size()) + " orientations");
  }
  frames_.reserve(static_cast<size_t>(T));
  p_WCm_.resize(T, 3);
  for (int t = 0; t < T; ++t) {
    frames_.emplace_back(model);
    TrajectoryFrameKinematics(model, traj, t, &frames_.back());
    p_WCm_.row(t) = CenterOfMass(model, frames_.back()).transpose();
  }
}

bool TrajectoryFk::Matches(const RobotModel& model, const RobotTrajectory& traj) const {
  if (&model != model_ || traj.q.rows() != q_.rows() || traj.q.cols() != q_.cols() ||
      traj.p_WR.rows() != p_WR_.rows() || traj.p_WR.cols() != p_WR_.cols() ||
      traj.R_WR.size() != R_WR_.size()) {
    return false;
  }
  if (traj.q != q_ || traj.p_WR != p_WR_) return false;
  for (size_t t = 0; t < R_WR_.size(); ++t) {
    if (traj.R_WR[t].coeffs() != R_WR_[t].coeffs()) return false;
  }
  return true;
}

TrajectoryFk TrajectoryFk::Slice(int begin, int end) const {
  if (begin < 0 || end < begin || end > frames()) {
    throw Error("trajectory FK: frames [" + std::to_string(begin) + ", " + std::to_string(end) +
                ") are outside its " + std::to_string(frames()) + " frames");
  }
  const int n = end - begin;
  TrajectoryFk out;
  out.model_ = model_;
  out.p_WR_ = p_WR_.middleRows(begin, n);
  out.q_ = q_.middleRows(begin, n);
  out.R_WR_.assign(R_WR_.begin() + begin, R_WR_.begin() + end);
  out.frames_.assign(frames_.begin() + begin, frames_.begin() + end);
  out.p_WCm_ = p_WCm_.middleRows(begin, n);
  return out;
}

}  // namespace ikeer::retarget
