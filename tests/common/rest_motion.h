// An SMPL-X motion at the rest pose (every joint angle, the root translation and the shape
// coefficients zero; 30 fps): the starting point of the tests' synthetic human motions.
#pragma once

#include <Eigen/Core>

#include "io/smplx_motion.h"

namespace ikeer::testing {

inline io::SmplxMotion RestSmplxMotion(int frames) {
  io::SmplxMotion m;
  m.fps = 30.0;
  m.poses = Eigen::MatrixXd::Zero(frames, 165);
  m.trans = Eigen::MatrixXd::Zero(frames, 3);
  m.betas = Eigen::VectorXd::Zero(300);
  return m;
}

}  // namespace ikeer::testing
