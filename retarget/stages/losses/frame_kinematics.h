// FK of one frame's parameter block x = [p_WR (3), q (num_q)] with the root orientation fixed,
// plus position Jacobians of body points with respect to x (3 x block_size, the column order
// of robot_kinematics.h). The scratch space the analytic loss costs share; one per cost (not
// thread-safe; Ceres runs single-threaded here).
#pragma once

#include <Eigen/Core>

#include "retarget/robot_kinematics.h"
#include "retarget/robot_model.h"

namespace ikeer::retarget {

// A point fixed to a body (a keypoint or a foot contact point).
struct BodyPoint {
  int body = 0;
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();
};

class FrameKinematics {
 public:
  explicit FrameKinematics(const RobotModel& model)
      : model_(&model), data_(model), J_(3, kRootColumns + model.num_q()) {}

  int block_size() const { return kRootColumns + model_->num_q(); }

  void Update(const Eigen::Matrix3d& R_WR, const double* x) {
    const Eigen::Map<const Eigen::Vector3d> p_WR(x);
    const Eigen::Map<const Eigen::VectorXd> q(x + kRootColumns, model_->num_q());
    ForwardKinematics(*model_, p_WR, R_WR, q, &data_);
  }
  // World pose of `body`, valid after Update().
  const Pose<double>& X_WB(int body) const { return data_.X_WB[static_cast<size_t>(body)]; }
  Eigen::Vector3d Position(const BodyPoint& p) const {
    return TransformPoint(data_.X_WB[static_cast<size_t>(p.body)], p.p_BP);
  }
  // d p_W / d x, valid after Update(); the returned matrix is reused by the next call.
  const Eigen::MatrixXd& Jacobian(const BodyPoint& p) {
    BodyPointJacobian(*model_, data_, p.body, Position(p), J_);
    return J_;
  }
  // The whole-body centre of mass and d p_WCm / d x, valid after Update() (the matrix is reused
  // by the next Jacobian call).
  Eigen::Vector3d CenterOfMassPosition() const { return CenterOfMass(*model_, data_); }
  const Eigen::MatrixXd& CenterOfMassJacobian() {
    retarget::CenterOfMassJacobian(*model_, data_, J_);
    return J_;
  }

 private:
  const RobotModel* model_;
  RobotData<double> data_;
  Eigen::MatrixXd J_;
};

}  // namespace ikeer::retarget
