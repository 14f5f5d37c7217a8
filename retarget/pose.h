// A rigid transform X_AB (the pose of frame B measured in frame A): rotation R_AB and
// translation p_AB, templated on the scalar so the robot's forward kinematics runs on `double`
// and on `ceres::Jet` alike.
//
//   Pose<double> X_WB = X_WP * X_PB;           // compose: frames cancel inwards
//   Eigen::Vector3d p_WQ = X_WB * p_BQ;        // a point measured in B, re-expressed in W
//   Pose<double> X_BW = X_WB.inverse();
//
// Why not Eigen::Isometry3: it stores a 4x4 matrix (a third more flops per product and a
// homogeneous row nobody needs), and mixing a `Jet` pose with the model's constant `double`
// offsets would need casts at every step. `Compose` and `TransformPoint` below take the
// constant `double` operand directly, so Jet code pays only Jet x double products for it.
#pragma once

#include <Eigen/Core>

namespace ikeer::retarget {

template <typename T>
struct Pose {
  using Matrix3 = Eigen::Matrix<T, 3, 3>;
  using Vector3 = Eigen::Matrix<T, 3, 1>;

  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();

  Pose() = default;
  Pose(const Matrix3& R_AB, const Vector3& p_AB) : R(R_AB), p(p_AB) {}

  static Pose Identity() { return Pose(); }

  // X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return Pose(R * X_BC.R, p + R * X_BC.p); }

  // p_AQ = X_AB * p_BQ.
  Vector3 operator*(const Vector3& p_BQ) const { return p + R * p_BQ; }

  // X_BA.
  Pose inverse() const {
    Pose X_BA;
    X_BA.R = R.transpose();
    X_BA.p = -(X_BA.R * p);
    return X_BA;
  }

  template <typename U>
  Pose<U> cast() const {
    return Pose<U>(R.template cast<U>(), p.template cast<U>());
  }
};

// p_AQ = X_AB * p_BQ for a scalar-T pose and a constant double point (no cast of the point).
template <typename T>
Eigen::Matrix<T, 3, 1> TransformPoint(const Pose<T>& X_AB, const Eigen::Vector3d& p_BQ) {
  Eigen::Matrix<T, 3, 1> p_AQ;
  for (int i = 0; i < 3; ++i) {
    p_AQ(i) = X_AB.p(i) + X_AB.R(i, 0) * p_BQ(0) + X_AB.R(i, 1) * p_BQ(1) + X_AB.R(i, 2) * p_BQ(2);
  }
  return p_AQ;
}

// R_AC = R_AB * R_BC with a constant double right factor.
template <typename T>
Eigen::Matrix<T, 3, 3> RotateBy(const Eigen::Matrix<T, 3, 3>& R_AB, const Eigen::Matrix3d& R_BC) {
  Eigen::Matrix<T, 3, 3> R_AC;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      R_AC(i, j) = R_AB(i, 0) * R_BC(0, j) + R_AB(i, 1) * R_BC(1, j) + R_AB(i, 2) * R_BC(2, j);
    }
  }
  return R_AC;
}

// X_AC = X_AB * X_BC with a constant double right factor (a frame's fixed offset in its body).
template <typename T>
Pose<T> Compose(const Pose<T>& X_AB, const Pose<double>& X_BC) {
  return Pose<T>(RotateBy(X_AB.R, X_BC.R), TransformPoint(X_AB, X_BC.p));
}

}  // namespace ikeer::retarget
