#include "retarget/robot_kinematics.h"

#include <Eigen/Geometry>
#include <string>

namespace ikeer::retarget {
namespace internal {

void ThrowQSizeError(const RobotModel& model, long size) {
  throw Error("ForwardKinematics: q has " + std::to_string(size) + " entries, robot '" +
              model.name() + "' (" + model.source() + ") has " + std::to_string(model.num_q()) +
              " joints");
}

void ThrowDataError(const RobotModel& model, size_t bodies, size_t points) {
  throw Error("RobotData (" + std::to_string(bodies) + " bodies, " + std::to_string(points) +
              " points) was not built for robot '" + model.name() + "' (" + model.source() + ": " +
              std::to_string(model.num_bodies()) + " bodies, " +
              std::to_string(model.num_points()) + " points)");
}

void ThrowIndexError(const RobotModel& model, const char* what, int index, int count) {
  throw Error(std::string(what) + " index " + std::to_string(index) +
              " is out of range for robot '" + model.name() + "' (" + model.source() + ", " +
              std::to_string(count) + " " + what + "s)");
}

}  // namespace internal

namespace {

void CheckJacobianShape(const RobotModel& model, const char* function,
                        const Eigen::Ref<Eigen::MatrixXd>& J) {
  const Eigen::Index cols = kRootColumns + model.num_q();
  if (J.rows() != 3 || J.cols() != cols) {
    throw Error(std::string(function) + ": J is " + std::to_string(J.rows()) + "x" +
                std::to_string(J.cols()) + ", robot '" + model.name() + "' needs 3x" +
                std::to_string(cols));
  }
}

// Adds scale * (a_W x (p_WP - p_WJ)) to the column of every joint between `body` and the root.
void AccumulatePointColumns(const RobotModel& model, const RobotData<double>& data, int body,
                            const Eigen::Vector3d& p_WP, double scale,
                            Eigen::Ref<Eigen::MatrixXd>& J) {
  const std::vector<RobotModel::Body>& bodies = model.bodies();
  for (int b = body; b > 0; b = bodies[b].parent) {
    const Pose<double>& X_WJ = data.X_WB[b];  // the joint frame moves with its child body
    const Eigen::Vector3d a_W = X_WJ.R * bodies[b].axis_J;
    J.col(kRootColumns + bodies[b].q_index) += scale * a_W.cross(p_WP - X_WJ.p);
  }
}

}  // namespace

void BodyPointJacobian(const RobotModel& model, const RobotData<double>& data, int body,
                       const Eigen::Vector3d& p_WP, Eigen::Ref<Eigen::MatrixXd> J) {
  internal::CheckData(model, data);
  internal::CheckIndex(model, "body", body, model.num_bodies());
  CheckJacobianShape(model, "BodyPointJacobian", J);
  J.setZero();
  J.leftCols<kRootColumns>().setIdentity();
  AccumulatePointColumns(model, data, body, p_WP, 1.0, J);
}

void PointJacobian(const RobotModel& model, const RobotData<double>& data, int point,
                   Eigen::Ref<Eigen::MatrixXd> J) {
  internal::CheckData(model, data);
  internal::CheckIndex(model, "point", point, model.num_points());
  BodyPointJacobian(model, data, model.point(point).body, data.p_WP[point], J);
}

void FramePositionJacobian(const RobotModel& model, const RobotData<double>& data, int frame,
                           Eigen::Ref<Eigen::MatrixXd> J) {
  const Pose<double> X_WF = FramePose(model, data, frame);
  BodyPointJacobian(model, data, model.frame(frame).body, X_WF.p, J);
}

void FrameAngularJacobian(const RobotModel& model, const RobotData<double>& data, int frame,
                          Eigen::Ref<Eigen::MatrixXd> J) {
  internal::CheckData(model, data);
  internal::CheckIndex(model, "frame", frame, model.num_frames());
  CheckJacobianShape(model, "FrameAngularJacobian", J);
  J.setZero();
  const std::vector<RobotModel::Body>& bodies = model.bodies();
  for (int b = model.frame(frame).body; b > 0; b = bodies[b].parent) {
    J.col(kRootColumns + bodies[b].q_index) = data.X_WB[b].R * bodies[b].axis_J;
  }
}

void CenterOfMassJacobian(const RobotModel& model, const RobotData<double>& data,
                          Eigen::Ref<Eigen::MatrixXd> J) {
  internal::CheckData(model, data);
  CheckJacobianShape(model, "CenterOfMassJacobian", J);
  J.setZero();
  J.leftCols<kRootColumns>().setIdentity();
  const double total = model.total_mass();
  if (total == 0.0) return;  // a massless robot: its "CoM" is the root origin (see CenterOfMass)
  const std::vector<RobotModel::Body>& bodies = model.bodies();
  for (int b = 1; b < model.num_bodies(); ++b) {
    if (bodies[b].mass == 0.0) continue;
    const Eigen::Vector3d p_WBcm = data.X_WB[b] * bodies[b].p_BBcm;
    AccumulatePointColumns(model, data, b, p_WBcm, bodies[b].mass / total, J);
  }
}

}  // namespace ikeer::retarget
