// The change of world frame from SMPL-X / BEAT2 (Y-up, body facing +Z, +X the subject's left)
// to the robot's URDF convention (Z-up, +X forward, +Y left).
//
// It is the proper rotation R_WS (W = robot world, S = SMPL-X world)
//     (x, y, z)_W = (z, x, y)_S,   R_WS = [[0,0,1],[1,0,0],[0,1,0]],   det R_WS = +1.
// Positions map as p_W = R_WS p_S. Orientations map as R_W = R_WS R_S R_WSᵀ: besides changing
// the world frame, each joint's own axes are relabelled the same way, so a joint at rest has
// R_W = I in the robot frame just as it has R_S = I in SMPL-X. Swapping y and z alone would be
// a reflection (det −1) that mirrors left and right; never do that.
//
// Because R_WS is a permutation, the mappings are index shuffles (no arithmetic, exact).
#pragma once

#include <Eigen/Core>

namespace ikeer::retarget {

// R_WS as a matrix (for composing with other transforms, and for tests).
template <typename T = double>
Eigen::Matrix<T, 3, 3> SmplxToRobotRotation() {
  Eigen::Matrix<T, 3, 3> R_WS;
  R_WS << T(0), T(0), T(1),  //
      T(1), T(0), T(0),      //
      T(0), T(1), T(0);
  return R_WS;
}

// p_W = R_WS p_S.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 1> SmplxToRobotPosition(
    const Eigen::MatrixBase<Derived>& p_S) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  return Eigen::Matrix<typename Derived::Scalar, 3, 1>(p_S(2), p_S(0), p_S(1));
}

// p_S = R_WSᵀ p_W.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 1> RobotToSmplxPosition(
    const Eigen::MatrixBase<Derived>& p_W) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  return Eigen::Matrix<typename Derived::Scalar, 3, 1>(p_W(1), p_W(2), p_W(0));
}

// R_W = R_WS R_S R_WSᵀ, i.e. R_W(i, j) = R_S(π(i), π(j)) with π = (2, 0, 1).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 3> SmplxToRobotOrientation(
    const Eigen::MatrixBase<Derived>& R_S) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(Derived, 3, 3);
  constexpr int kPi[3] = {2, 0, 1};
  Eigen::Matrix<typename Derived::Scalar, 3, 3> R_W;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R_W(i, j) = R_S(kPi[i], kPi[j]);
  }
  return R_W;
}

// R_S = R_WSᵀ R_W R_WS.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 3> RobotToSmplxOrientation(
    const Eigen::MatrixBase<Derived>& R_W) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(Derived, 3, 3);
  constexpr int kInv[3] = {1, 2, 0};
  Eigen::Matrix<typename Derived::Scalar, 3, 3> R_S;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R_S(i, j) = R_W(kInv[i], kInv[j]);
  }
  return R_S;
}

}  // namespace ikeer::retarget
