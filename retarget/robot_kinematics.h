// Forward kinematics of a RobotModel (floating base + revolute joints), templated on the
// scalar so one implementation serves `double` and `ceres::Jet` (autodiff IK costs), plus the
// analytic geometric Jacobians (double) that fast IK needs.
//
//   const RobotModel& model = description.model;
//   RobotData<double> data(model);                 // per thread; allocates once, here
//   ForwardKinematics(model, p_WR, R_WR, q, &data);  // q: num_q() entries, model's q order
//   const Pose<double> X_WF = FramePose(model, data, model.FrameIndex("left_rubber_hand"));
//   const Eigen::Vector3d& p_WToe = data.p_WP[model.PointIndex("left_toe")];
//   const Eigen::Vector3d p_WCm = CenterOfMass(model, data);
//
//   Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, kRootColumns + model.num_q());
//   PointJacobian(model, data, model.PointIndex("left_toe"), J);
//
// Inside a Ceres functor the same calls run on T = ceres::Jet<double, N>: keep a
// `RobotData<T>` per functor type and thread (it is not thread-safe), wrap the parameter
// blocks in Eigen::Map and pass them in. FK never allocates: every buffer lives in RobotData.
//
// Frames: W world, R root body (the model's root link), B any body, F any frame (URDF link),
// P a named point. Mistakes that are cheap to detect (q of the wrong size, a RobotData built
// for another model, an index out of range) throw Error.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "io/error.h"
#include "retarget/pose.h"
#include "retarget/robot_model.h"

namespace ikeer::retarget {

// Per-thread FK workspace (Pinocchio's Data), sized for one model at construction.
template <typename T>
struct RobotData {
  using Vector3 = Eigen::Matrix<T, 3, 1>;

  explicit RobotData(const RobotModel& model)
      : X_WB(static_cast<size_t>(model.num_bodies())),
        p_WP(static_cast<size_t>(model.num_points()), Vector3::Zero()) {}

  std::vector<Pose<T>> X_WB;  // world pose of every body, in the model's body order
  std::vector<Vector3> p_WP;  // world position of every named point, in the model's point order
};

namespace internal {

[[noreturn]] void ThrowQSizeError(const RobotModel& model, long size);
[[noreturn]] void ThrowDataError(const RobotModel& model, size_t bodies, size_t points);
[[noreturn]] void ThrowIndexError(const RobotModel& model, const char* what, int index, int count);

template <typename T>
void CheckData(const RobotModel& model, const RobotData<T>& data) {
  if (data.X_WB.size() != static_cast<size_t>(model.num_bodies()) ||
      data.p_WP.size() != static_cast<size_t>(model.num_points())) {
    ThrowDataError(model, data.X_WB.size(), data.p_WP.size());
  }
}

inline void CheckIndex(const RobotModel& model, const char* what, int index, int count) {
  if (index < 0 || index >= count) ThrowIndexError(model, what, index, count);
}

}  // namespace internal

// Computes the world pose of every body and the world position of every named point.
//   p_WR, R_WR: pose of the root link in W (3-vector, 3x3 rotation matrix);
//   q: the model's joints in its q order (model.num_q() entries).
// One pass over the bodies in topological order: X_WB = X_WP * X_PB(q_b), with
// R_PB(q) = A + sin q B + (1 - cos q) C (Rodrigues, pre-multiplied; see RobotModel::Body).
template <typename T, typename DerivedP, typename DerivedR, typename DerivedQ>
void ForwardKinematics(const RobotModel& model, const Eigen::MatrixBase<DerivedP>& p_WR,
                       const Eigen::MatrixBase<DerivedR>& R_WR,
                       const Eigen::MatrixBase<DerivedQ>& q, RobotData<T>* data) {
  static_assert(std::is_same<typename DerivedP::Scalar, T>::value &&
                    std::is_same<typename DerivedR::Scalar, T>::value &&
                    std::is_same<typename DerivedQ::Scalar, T>::value,
                "ForwardKinematics: p_WR, R_WR, q and RobotData must share one scalar type");
  EIGEN_STATIC_ASSERT_VECTOR_SPECIFIC_SIZE(DerivedP, 3);
  EIGEN_STATIC_ASSERT_MATRIX_SPECIFIC_SIZE(DerivedR, 3, 3);
  EIGEN_STATIC_ASSERT_VECTOR_ONLY(DerivedQ);
  using std::cos;
  using std::sin;
  if (q.size() != model.num_q()) internal::ThrowQSizeError(model, static_cast<long>(q.size()));
  internal::CheckData(model, *data);

  const std::vector<RobotModel::Body>& bodies = model.bodies();
  Pose<T>* const X_WB = data->X_WB.data();
  X_WB[0].R = R_WR;
  X_WB[0].p = p_WR;
  const int num_bodies = model.num_bodies();
  for (int b = 1; b < num_bodies; ++b) {
    const RobotModel::Body& body = bodies[b];
    const T& q_b = q(body.q_index);
    const T s = sin(q_b);
    const T omc = T(1.0) - cos(q_b);
    Eigen::Matrix<T, 3, 3> R_PB;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        R_PB(i, j) = body.A(i, j) + s * body.B(i, j) + omc * body.C(i, j);
      }
    }
    const Pose<T>& X_WP = X_WB[body.parent];
    X_WB[b].p = TransformPoint(X_WP, body.X_PJ.p);
    X_WB[b].R.noalias() = X_WP.R * R_PB;
  }

  const std::vector<RobotModel::Point>& points = model.points();
  const int num_points = model.num_points();
  for (int k = 0; k < num_points; ++k) {
    data->p_WP[k] = TransformPoint(X_WB[points[k].body], points[k].p_BP);
  }
}

// World pose of frame `frame` (a URDF link) from a finished FK pass.
template <typename T>
Pose<T> FramePose(const RobotModel& model, const RobotData<T>& data, int frame) {
  internal::CheckIndex(model, "frame", frame, model.num_frames());
  const RobotModel::Frame& f = model.frame(frame);
  return Compose(data.X_WB[f.body], f.X_BF);
}

// World position of named point `point` (the same as data.p_WP[point], checked).
template <typename T>
const Eigen::Matrix<T, 3, 1>& PointPosition(const RobotModel& model, const RobotData<T>& data,
                                            int point) {
  internal::CheckIndex(model, "point", point, model.num_points());
  return data.p_WP[point];
}

// Standard gravity (m/s²): the balance check's and the zmp loss's g.
inline constexpr double kStandardGravity = 9.80665;

// Whole-body centre of mass in W: the mass-weighted mean of the bodies' centres of mass
// (each body's inertial already includes the links fixed to it).
template <typename T>
Eigen::Matrix<T, 3, 1> CenterOfMass(const RobotModel& model, const RobotData<T>& data) {
  internal::CheckData(model, data);
  Eigen::Matrix<T, 3, 1> moment = Eigen::Matrix<T, 3, 1>::Zero();
  const std::vector<RobotModel::Body>& bodies = model.bodies();
  for (int b = 0; b < model.num_bodies(); ++b) {
    const double m = bodies[b].mass;
    if (m == 0.0) continue;
    const Eigen::Matrix<T, 3, 1> p_WBcm = TransformPoint(data.X_WB[b], bodies[b].p_BBcm);
    for (int i = 0; i < 3; ++i) moment(i) += m * p_WBcm(i);
  }
  const double total = model.total_mass();
  if (total == 0.0) return data.X_WB[0].p;
  for (int i = 0; i < 3; ++i) moment(i) /= total;
  return moment;
}

// ---- Analytic geometric Jacobians (double), from one finished FK pass. ----
//
// Every Jacobian has 3 rows and kRootColumns + num_q() columns: first the root translation
// p_WR (3 columns), then the joints in q order. Column for the joint of body J on the path
// from body B to the root:
//   position of a point P of B: a_W x (p_WP - p_WJ),   orientation of B: a_W,
// with a_W = R_WJ axis_J the joint axis and p_WJ the joint origin in W; other joints: 0.
// The root's orientation is not a column: for a perturbation R_WR <- exp([w_W]x) R_WR with w_W
// in W, dp_WP/dw_W = -[p_WP - p_WR]x and the angular Jacobian is the identity, so a caller
// can append those three columns in whatever rotation parameterisation it uses.
// `J` is overwritten (it may be any 3 x (3 + num_q()) block, e.g. rows of a larger matrix).
inline constexpr int kRootColumns = 3;

// Position Jacobian of a point fixed to `body` whose world position (after FK) is p_WP.
void BodyPointJacobian(const RobotModel& model, const RobotData<double>& data, int body,
                       const Eigen::Vector3d& p_WP, Eigen::Ref<Eigen::MatrixXd> J);

// Position Jacobian of named point `point`.
void PointJacobian(const RobotModel& model, const RobotData<double>& data, int point,
                   Eigen::Ref<Eigen::MatrixXd> J);

// Position Jacobian of the origin of frame `frame`.
void FramePositionJacobian(const RobotModel& model, const RobotData<double>& data, int frame,
                           Eigen::Ref<Eigen::MatrixXd> J);

// Angular Jacobian of frame `frame` (w_WF = J qdot; the root translation columns are zero).
void FrameAngularJacobian(const RobotModel& model, const RobotData<double>& data, int frame,
                          Eigen::Ref<Eigen::MatrixXd> J);

// Jacobian of the whole-body centre of mass: the mass-weighted mean of the bodies' CoM
// Jacobians.
void CenterOfMassJacobian(const RobotModel& model, const RobotData<double>& data,
                          Eigen::Ref<Eigen::MatrixXd> J);

}  // namespace ikeer::retarget
