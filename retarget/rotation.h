// Rotation parameterisations used by the human and robot kinematics and by the losses:
// axis-angle (SMPL-X's pose format) to rotation matrix and quaternion, and the continuous 6D
// representation of Zhou et al. (CVPR 2019) that the robot-native output stores.
//
// Everything is templated on the scalar so the same code runs on `double` and on `ceres::Jet`
// (autodiff). Small angles use a Taylor series in θ² instead of dividing by θ: the value is
// exact to double precision there, and derivatives stay finite at exactly zero rotation (a
// `sqrt` of the squared norm would have an infinite derivative there, which poisons autodiff).
//
//   Eigen::Matrix3d R = AxisAngleToRotation(Eigen::Vector3d(0, -M_PI / 2, 0));
//   Eigen::Matrix<double, 6, 1> r6 = RotationTo6D(R);   // first two columns
//   Eigen::Matrix3d R2 = RotationFrom6D(r6);            // Gram-Schmidt back to SO(3)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace ikeer::retarget {

// Below this θ² the Taylor series is used; its first dropped term (θ⁶/5040) is then < 1e-33.
inline constexpr double kSmallAngleSquared = 1e-10;

// [w]×, the cross-product matrix: Skew(w) * v == w.cross(v).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 3> Skew(const Eigen::MatrixBase<Derived>& w) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using T = typename Derived::Scalar;
  Eigen::Matrix<T, 3, 3> K;
  K << T(0), -w(2), w(1),  //
      w(2), T(0), -w(0),   //
      -w(1), w(0), T(0);
  return K;
}

// Rodrigues' formula for the rotation by |w| radians about w/|w| (right-hand rule):
//   R = cos θ · I + (sin θ / θ) [w]× + ((1 − cos θ) / θ²) w wᵀ.
// (1 − cos θ) is evaluated as 2 sin²(θ/2), which does not cancel for small θ.
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 3> AxisAngleToRotation(
    const Eigen::MatrixBase<Derived>& w) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using T = typename Derived::Scalar;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w(0) * w(0) + w(1) * w(1) + w(2) * w(2);
  T a;  // sin θ / θ
  T b;  // (1 − cos θ) / θ²
  T c;  // cos θ
  if (theta2 < T(kSmallAngleSquared)) {
    a = T(1) - theta2 / T(6) + theta2 * theta2 / T(120);
    b = T(0.5) - theta2 / T(24) + theta2 * theta2 / T(720);
    c = T(1) - b * theta2;
  } else {
    // Everything from one sin/cos pair of θ/2 (the compiler fuses it into one sincos call):
    // sin θ = 2 s c, 1 − cos θ = 2 s², cos θ = 1 − 2 s².
    const T theta = sqrt(theta2);
    const T s = sin(T(0.5) * theta);
    const T c_half = cos(T(0.5) * theta);
    a = T(2) * s * c_half / theta;
    b = T(2) * s * s / theta2;
    c = T(1) - b * theta2;
  }
  const T aw0 = a * w(0), aw1 = a * w(1), aw2 = a * w(2);
  const T bw00 = b * w(0) * w(0), bw11 = b * w(1) * w(1), bw22 = b * w(2) * w(2);
  const T bw01 = b * w(0) * w(1), bw02 = b * w(0) * w(2), bw12 = b * w(1) * w(2);
  Eigen::Matrix<T, 3, 3> R;
  R << c + bw00, bw01 - aw2, bw02 + aw1,  //
      bw01 + aw2, c + bw11, bw12 - aw0,   //
      bw02 - aw1, bw12 + aw0, c + bw22;
  return R;
}

// The unit quaternion of the same rotation: (cos(θ/2), sin(θ/2) · w/θ).
template <typename Derived>
Eigen::Quaternion<typename Derived::Scalar> AxisAngleToQuaternion(
    const Eigen::MatrixBase<Derived>& w) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 3);
  using T = typename Derived::Scalar;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w(0) * w(0) + w(1) * w(1) + w(2) * w(2);
  T k;  // sin(θ/2) / θ
  T qw;
  if (theta2 < T(kSmallAngleSquared)) {
    k = T(0.5) - theta2 / T(48) + theta2 * theta2 / T(3840);
    qw = T(1) - theta2 / T(8) + theta2 * theta2 / T(384);
  } else {
    const T theta = sqrt(theta2);
    k = sin(T(0.5) * theta) / theta;
    qw = cos(T(0.5) * theta);
  }
  return Eigen::Quaternion<T>(qw, k * w(0), k * w(1), k * w(2));
}

// Axis-angle of a rotation matrix (angle in [0, π]). Double only: it is for reading results
// (e.g. writing SMPL-X-style poses), never inside an autodiff cost.
inline Eigen::Vector3d RotationToAxisAngle(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The 6D representation: the FIRST TWO COLUMNS of R (Zhou et al.'s convention), stacked
// column by column: (R00, R10, R20, R01, R11, R21).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 6, 1> RotationTo6D(const Eigen::MatrixBase<Derived>& R) {
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(Derived, 3, 3);
  Eigen::Matrix<typename Derived::Scalar, 6, 1> r6;
  r6 << R.col(0), R.col(1);
  return r6;
}

// Inverse of RotationTo6D for any 6-vector whose halves are not parallel: Gram-Schmidt on the
// two columns, third column by the cross product, so the result is always in SO(3).
template <typename Derived>
Eigen::Matrix<typename Derived::Scalar, 3, 3> RotationFrom6D(const Eigen::MatrixBase<Derived>& r6) {
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(Derived, 6);
  using T = typename Derived::Scalar;
  const Eigen::Matrix<T, 3, 1> a1 = r6.template head<3>();
  const Eigen::Matrix<T, 3, 1> a2 = r6.template tail<3>();
  const Eigen::Matrix<T, 3, 1> b1 = a1.normalized();
  const Eigen::Matrix<T, 3, 1> b2 = (a2 - b1.dot(a2) * b1).normalized();
  Eigen::Matrix<T, 3, 3> R;
  R.col(0) = b1;
  R.col(1) = b2;
  R.col(2) = b1.cross(b2);
  return R;
}

}  // namespace ikeer::retarget
